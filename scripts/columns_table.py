#!/usr/bin/env python3
"""Chosen columns of a campaign's summary as a Markdown table, rows sorted by the columns in
the order given.

usage: scripts/columns_table.py SUMMARY[@KEY=VALUE] COL[,COL…] [--md OUT.md]

SUMMARY is an `ibsweep run` folder or a summary .parquet (scripts/run_tables.py); floats are
printed to 5 significant digits.
"""
import sys

from run_tables import emit, read_summary, take_md


def cell(v):
    return f"{v:.5g}" if isinstance(v, float) else ("–" if v is None else str(v))


def main():
    args = sys.argv[1:]
    md, args = take_md(args)
    if len(args) != 2:
        sys.exit(__doc__)
    cols = args[1].split(",")
    d = read_summary(args[0]).select(cols).sort(cols)
    lines = ["| " + " | ".join(cols) + " |", "|" + "---|" * len(cols)]
    lines += ["| " + " | ".join(cell(v) for v in row) + " |" for row in d.iter_rows()]
    emit("\n".join(lines) + "\n", md)


if __name__ == "__main__":
    main()
