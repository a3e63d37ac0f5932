#!/usr/bin/env python3
"""Per case and setting of an `ibsweep converge` folder: each filament's largest length error
(the state before the filters, %) and half-turns, from each setting's summary.parquet.

usage: scripts/converge_stretch.py CONVERGE_OUT [--md OUT.md]

The converge tables (converge.md) carry the campaign observables; this is the stretch the
spacing filter exists to remove, which they do not carry.
"""
import sys
from pathlib import Path

import polars as pl

from run_tables import emit, take_md


def main():
    args = sys.argv[1:]
    md, args = take_md(args)
    if len(args) != 1:
        sys.exit(__doc__)
    out = Path(args[0])
    lines = ["| setting | K | Kb | L | max length error f1 / f2 (%) | half-turns f1 / f2 |",
             "|---|---|---|---|---|---|"]
    for summary in sorted(out.glob("*/summary.parquet")):
        d = pl.read_parquet(summary).sort(["L", "K", "Kb"])
        for r in d.iter_rows(named=True):
            lines.append(f"| {summary.parent.name} | {r['K']:g} | {r['Kb']:g} | {r['L']:g} | "
                         f"{r['f1_max_length_error_pct']:.2f} / {r['f2_max_length_error_pct']:.2f}"
                         f" | {r['f1_tumbling_half_turns']} / {r['f2_tumbling_half_turns']} |")
    emit("\n".join(lines) + "\n", md)


if __name__ == "__main__":
    main()
