#!/usr/bin/env python3
"""The contact law's strength and dt on one pair (results/every_knob/contact_strength.toml):
per case the closest approach of the centre lines in hydrodynamic radii a, each filament's
min β and class, and t_sb; then the closest approach's distance from the law's range (3a with
contact_gap = 1) against the strength, and the power it falls with.

usage: scripts/contact_strength_table.py SUMMARY [--md OUT.md]

SUMMARY is an `ibsweep run` folder or a summary .parquet (scripts/run_tables.py) of cases with
the Gaussian kernel, one σ and one contact_gap (the radius and the reach are theirs).
"""
import math
import sys

import polars as pl

from run_tables import emit, read_summary, take_md

EULER_GAMMA = 0.5772156649015329


def main():
    args = sys.argv[1:]
    md, args = take_md(args)
    if len(args) != 1:
        sys.exit(__doc__)
    d = read_summary(args[0]).sort(["dt", "contact_strength"], descending=[True, False])
    for col in ("kernel", "kernel_sigma", "contact_gap"):
        if d[col].n_unique() != 1:
            sys.exit(f"{args[0]}: `{col}` differs between cases; one table per body and law")
    if d["kernel"][0] != "gaussian":
        sys.exit(f"{args[0]}: kernel `{d['kernel'][0]}`; this table knows the Gaussian's radius")
    # the Gaussian's hydrodynamic radius (src/ib/kernel.rs, gaussian_radius_in_sigma) and the
    # law's reach (src/body/contact.rs, Contact::in_radii)
    a = 2.0 * math.exp(-0.5 * EULER_GAMMA) * d["kernel_sigma"][0]
    reach = (2.0 + d["contact_gap"][0]) * a
    lines = [f"a = {a:.5f}; the repulsion acts below centre lines {reach:.5f} apart "
             f"({2 + d['contact_gap'][0]:g}a).", "",
             "| strength | dt | closest approach (a) | min β f1 / f2 (°) | class f1 / f2 | "
             "t_sb f1 | status |", "|---|---|---|---|---|---|---|"]
    for r in d.iter_rows(named=True):
        t_sb = "–" if r["f1_t_sb"] is None else f"{r['f1_t_sb']:.4f}"
        lines.append(f"| {r['contact_strength']:.0e} | {r['dt']:g} | "
                     f"{r['min_body_gap'] / a:.3f} | {r['f1_min_beta_deg']:.2f} / "
                     f"{r['f2_min_beta_deg']:.2f} | {r['f1_orbit_class']} / "
                     f"{r['f2_orbit_class']} | {t_sb} | {r['status']} |")
    base = d.filter(pl.col("dt") == d["dt"].max()).sort("contact_strength")
    lines += ["", "At the campaign's dt: the approach's shortfall from the range, (3a − d)/a, "
              "and its local power in the strength.", "",
              "| strength | shortfall (a) | power |", "|---|---|---|"]
    prev = None
    for r in base.iter_rows(named=True):
        short = (reach - r["min_body_gap"]) / a
        power = "–"
        if prev is not None and short > 0 and prev[1] > 0:
            power = f"{math.log(short / prev[1]) / math.log(r['contact_strength'] / prev[0]):.2f}"
        lines.append(f"| {r['contact_strength']:.0e} | {short:.3f} | {power} |")
        prev = (r["contact_strength"], short)
    emit("\n".join(lines) + "\n", md)


if __name__ == "__main__":
    main()
