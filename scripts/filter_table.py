#!/usr/bin/env python3
"""The spacing-filter tables of results/filter/README.md (issue 33 item 3): per case (K, Kb),
min β, class, half-turns, the largest link stretch before the filter and the elastic energy
the filter removed (as a fraction of the largest elastic energy), for every filter cutoff,
N, Ks and grid the campaign ran.

usage: python3 scripts/filter_table.py RUN [RUN ...] [--md OUT.md]
RUN: an `ibsweep run` folder (its summary.parquet) of results/filter/*.toml."""
import sys
from pathlib import Path

import polars as pl

from run_tables import emit, take_md

COLUMNS = ["K", "Kb", "scheme", "nx", "ny", "Ks", "N", "spacing_filter", "min_beta_deg",
           "orbit_class", "tumbling_half_turns", "max_length_error_pct",
           "filter_energy_fraction"]


def main(argv):
    md, argv = take_md(argv)
    if not argv:
        sys.exit(__doc__)
    frames = [pl.read_parquet(Path(a) / "summary.parquet") for a in argv]
    d = pl.concat([f.select(COLUMNS + ["status"]) for f in frames], how="vertical_relaxed")
    d = d.sort(["K", "Kb", "scheme", "nx", "Ks", "N", "spacing_filter"], descending=[
        True, False, False, False, False, False, False])
    head = ["K", "Kb", "scheme (grid)", "Ks", "N", "filter (σ)", "min β", "class",
            "half-turns", "max stretch %", "filter energy / elastic"]
    out = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for r in d.iter_rows(named=True):
        if r["status"] != "done":
            out.append(f"| {r['K']:g} | {r['Kb']:g} | {r['scheme']} | {r['Ks']:g} | {r['N']} | "
                       f"{r['spacing_filter']:g} | {r['status']} | | | | |")
            continue
        grid = "" if r["scheme"] == "stokeslet" else f" ({r['nx']}×{r['ny']})"
        out.append(
            f"| {r['K']:g} | {r['Kb']:g} | {r['scheme']}{grid} | {r['Ks']:g} | {r['N']} | "
            f"{r['spacing_filter']:g} | {r['min_beta_deg']:.2f} | {r['orbit_class']} | "
            f"{r['tumbling_half_turns']} | {r['max_length_error_pct']:.2f} | "
            f"{r['filter_energy_fraction']:.3g} |")
    emit("\n".join(out) + "\n", md)


if __name__ == "__main__":
    main(sys.argv[1:])
