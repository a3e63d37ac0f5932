#!/usr/bin/env python3
"""Issue 33, the spacing filter's literature branch: the N ladders of the orbit map under the
grid-free method, for the default filtered filament (springs Ks = 2e4, filter 4σ) and for the
inextensible one (line tension, no filter), and how each level compares with Fig. 4.10.

usage: scripts/inextensible_table.py FILTERED INEXT [INEXT ...] [--md OUT.md]

FILTERED: the `ibsweep run` folder or summary of results/inextensible/orbit_filtered_n.toml;
INEXT: those of orbit_inextensible.toml (and orbit_inextensible_below_guard.parquet for the
N = 26, 31 rows run before the constraint refused them), merged. Prints Markdown: per model and
N step, the largest and median |Δ min β| over the 42 cases and the class and half-turn changes;
per model and N, the class counts, the agreement with Fig. 4.10 (×100) and the tumbling; per
case, min β / class / half-turns at each inextensible N and for the filtered default (N = 26).
"""
import sys

import polars as pl

from run_tables import emit, read_summary, take_md
from sigma_table import class_counts

KEYS = ["K", "Kb"]
SIGMA = 1.0 / 128.0


def levels(d):
    d = d.filter(pl.col("status") == "done")
    return {n: d.filter(pl.col("N") == n).sort(KEYS) for n in sorted(set(d["N"]))}


def ds_over_sigma(n, length=0.1):
    return length / (n - 1) / SIGMA


def steps(name, lv):
    out = []
    ns = list(lv)
    for a, b in zip(ns, ns[1:]):
        j = lv[a].join(lv[b], on=KEYS, suffix="_b")
        d = (j["min_beta_deg"] - j["min_beta_deg_b"]).abs()
        cls = (j["orbit_class"] != j["orbit_class_b"]).sum()
        turns = (j["tumbling_half_turns"] != j["tumbling_half_turns_b"]).sum()
        over = (d > 0.5).sum()
        out.append(f"| {name} | {a} → {b} | {ds_over_sigma(a):.2f} → {ds_over_sigma(b):.2f} | "
                   f"{j.height} | {d.max():.2f} | {d.median():.2f} | {over} | {cls} | {turns} |")
    return out


def summary_row(label, d):
    counts, agree = class_counts(d)
    t = d["tumbling_half_turns"]
    return (f"| {label} | {' / '.join(map(str, counts))} | {agree} of {d.height} | "
            f"{t.max()}, {(t > 1).sum()} |")


def main(argv):
    md, argv = take_md(argv)
    filt = levels(read_summary(argv[1]))
    inext = levels(pl.concat([read_summary(r) for r in argv[2:]], how="diagonal_relaxed"))
    out = ["| model | N step | ds/σ | cases | max \\|Δ min β\\| (°) | median (°) | > 0.5° | "
           "class changes | half-turn changes |", "|---|---|---|---|---|---|---|---|---|"]
    out += steps("filtered springs (default)", filt) + steps("inextensible", inext)
    out += ["", "| model, N | rigid / springy / C / S+complex | agree with Fig. 4.10 (×100) | "
            "half-turns: max, cases > 1 |", "|---|---|---|---|"]
    out += [summary_row(f"filtered springs, N = {n}", d) for n, d in filt.items()]
    out += [summary_row(f"inextensible, N = {n}", d) for n, d in inext.items()]
    ns = list(inext)
    out += ["", "Each cell: min β (°), class, half-turns.", "",
            "| K | Kb | VFF | " + " | ".join(f"inextensible N = {n}" for n in ns)
            + " | filtered, N = 26 |", "|" + "---|" * (4 + len(ns))]
    cell = lambda r: f"{r['min_beta_deg']:.1f}, {r['orbit_class']}, {r['tumbling_half_turns']}"
    for i, r in enumerate(inext[ns[0]].iter_rows(named=True)):
        cells = [cell(inext[n].row(i, named=True)) for n in ns]
        cells.append(cell(filt[26].row(i, named=True)) if 26 in filt else "–")
        out.append(f"| {r['K']:g} | {r['Kb']:g} | {r['VFF']:.3g} | " + " | ".join(cells) + " |")
    emit("\n".join(out) + "\n", md)


if __name__ == "__main__":
    main(sys.argv)
