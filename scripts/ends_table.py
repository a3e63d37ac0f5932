#!/usr/bin/env python3
"""Issue 33, the points along the body: how far the orbit map's min β is from its limit in N,
with the thesis's interior bending sum and with the trapezoid end terms (`bending_trapezoid`).

usage: scripts/ends_table.py RUN [RUN ...] [--md OUT.md]

Each RUN is a summary (folder or .parquet, `@KEY=VALUE` allowed, see run_tables.py) of
free_filament_shear cases that differ in N and `bending_trapezoid` (absent: false); the runs
are merged. Per scheme, the limit of a case is its min β at the largest N with the end terms
(both sums share the limit; the interior sum's first-order Richardson value is printed beside
it as a check). Prints Markdown: per scheme, sum and N, the largest and median |min β − limit|
over the cases, how many exceed 0.5° and how many classes differ from the limit's; per
scheme, sum and N, the class counts and the agreement with Fig. 4.10 (thesis boundaries ×100,
C, S and complex counted as bent); then per case, min β at each N for both sums.
"""
import sys

import polars as pl

from run_tables import emit, read_summary, take_md
from sigma_table import class_counts

KEYS = ["K", "Kb"]
TOL = 0.5


def load(specs):
    d = pl.concat([read_summary(s) for s in specs], how="diagonal_relaxed")
    if "bending_trapezoid" not in d.columns:
        d = d.with_columns(pl.lit(False).alias("bending_trapezoid"))
    d = d.with_columns(pl.col("bending_trapezoid").fill_null(False))
    d = d.filter(pl.col("status") == "done")
    return d.unique(subset=["scheme", *KEYS, "N", "bending_trapezoid"], keep="first")


def richardson(rows):
    """First-order limit in ds = 1/(N−1) from the two largest N of one case's rows."""
    if len(rows) < 2:
        return None
    (n1, b1), (n2, b2) = rows[-2], rows[-1]
    h1, h2 = 1.0 / (n1 - 1), 1.0 / (n2 - 1)
    return b2 - (b1 - b2) * h2 / (h1 - h2)


def tables(d):
    out = []
    for scheme in sorted(set(d["scheme"])):
        s = d.filter(pl.col("scheme") == scheme)
        trap = s.filter(pl.col("bending_trapezoid"))
        if trap.is_empty():
            continue
        n_lim = trap["N"].max()
        lim = trap.filter(pl.col("N") == n_lim).select(
            *KEYS, pl.col("min_beta_deg").alias("limit"), pl.col("orbit_class").alias("limit_class"))
        out.append(f"## {scheme}: limit = the end terms at N = {n_lim}\n")
        out.append("| sum | N | cases | max \\|min β − limit\\| (°) | median (°) | > 0.5° | "
                   "classes ≠ limit's |")
        out.append("|---|---|---|---|---|---|---|")
        for rule, name in ((False, "interior (thesis)"), (True, "trapezoid ends")):
            r = s.filter(pl.col("bending_trapezoid") == rule)
            for n in sorted(set(r["N"])):
                j = r.filter(pl.col("N") == n).join(lim, on=KEYS)
                e = (j["min_beta_deg"] - j["limit"]).abs()
                changed = (j["orbit_class"] != j["limit_class"]).sum()
                out.append(f"| {name} | {n} | {len(j)} | {e.max():.2f} | {e.median():.2f} | "
                           f"{(e > TOL).sum()} | {changed} |")
        out.append("")
        out.append("| sum | N | rigid / springy / C / S+complex | agree with Fig. 4.10 (×100) |")
        out.append("|---|---|---|---|")
        for rule, name in ((False, "interior (thesis)"), (True, "trapezoid ends")):
            r = s.filter(pl.col("bending_trapezoid") == rule)
            for n in sorted(set(r["N"])):
                c = r.filter(pl.col("N") == n)
                if c.height < 10:  # a ladder of a few cases says nothing about the map
                    continue
                counts, agree = class_counts(c)
                out.append(f"| {name} | {n} | {' / '.join(map(str, counts))} | "
                           f"{agree} of {c.height} |")
        out.append("")
        ns = sorted(set(s["N"]))
        out.append("| K | Kb | sum | " + " | ".join(f"N = {n}" for n in ns)
                   + " | interior's Richardson limit |")
        out.append("|---|---|---|" + "---|" * (len(ns) + 1))
        for key in s.select(KEYS).unique().sort(KEYS).iter_rows():
            c = s.filter((pl.col("K") == key[0]) & (pl.col("Kb") == key[1]))
            for rule, name in ((False, "interior"), (True, "trapezoid")):
                r = c.filter(pl.col("bending_trapezoid") == rule).sort("N")
                by_n = dict(zip(r["N"], r["min_beta_deg"]))
                cells = [f"{by_n[n]:.2f}" if n in by_n else "" for n in ns]
                rich = richardson(list(by_n.items())) if not rule else None
                extra = f"{rich:.2f}" if rich is not None else ""
                out.append(f"| {key[0]:g} | {key[1]:g} | {name} | " + " | ".join(cells)
                           + f" | {extra} |")
        out.append("")
    return "\n".join(out)


def main(argv):
    md, args = take_md(argv[1:])
    if not args:
        sys.exit(__doc__)
    emit(tables(load(args)), md)


if __name__ == "__main__":
    main(sys.argv)
