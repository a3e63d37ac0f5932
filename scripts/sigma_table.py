#!/usr/bin/env python3
"""The σ table of issue 33 item 7: how the campaign observables move with the filament's
thickness (the Gaussian's σ), at fixed σ/h, with everything else held.

usage: scripts/sigma_table.py orbit     LABEL::RUN [LABEL::RUN ...]
       scripts/sigma_table.py two       LABEL::RUN [LABEL::RUN ...]
       scripts/sigma_table.py membrane  LABEL::RUN [LABEL::RUN ...]

RUN is an `ibsweep run` folder or a summary .parquet; LABEL names its row (e.g. "IB σ = 1/64").
A RUN may end in `@sigma=S` to keep only the cases of that kernel_sigma (one folder that swept
σ). Prints Markdown:
- orbit: per run, the class counts, the agreement with Fig. 4.10's classes read ×100
  (boundaries VFF 16 / 131 / 1067; C and S count as one bent class), the VFF where min β
  crosses 175° (rigid/springy) and 90° (springy/C) per K (log-linear between the two cases
  that bracket it), the tumbling half-turns (largest, cases above one), and t_sb against
  the same method's σ = 1/128 row (the label's first word names the method; median relative
  change on the cases both have);
- two: per case of the first run, each run's f1/f2 class, half-turns and t_sb;
- membrane: per case, each run's flow-rate ratio, and its change against the first run.
"""
import math
import sys

import polars as pl

from run_tables import read_summary

THESIS = (16.0, 131.0, 1067.0)


def load(spec):
    """The finished cases of `PATH[@KEY=VALUE]`."""
    return read_summary(spec).filter(pl.col("status") == "done")


def thesis_class(vff):
    return ("rigid" if vff < THESIS[0] else "springy" if vff < THESIS[1]
            else "C" if vff < THESIS[2] else "S")


def bent(c):
    return "C" if c in ("C", "S", "complex") else c


def class_counts(d):
    """(rigid, springy, C, S + complex) counts of `d`'s orbit classes, and how many agree with
    Fig. 4.10's boundaries at their VFF (C, S and complex counted as bent)."""
    classes = list(d["orbit_class"])
    counts = [classes.count("rigid"), classes.count("springy"), classes.count("C"),
              sum(c in ("S", "complex") for c in classes)]
    agree = sum(bent(c) == bent(thesis_class(v)) for c, v in zip(classes, d["VFF"]))
    return counts, agree


def crossing(rows, level):
    """VFF where min β first drops below `level` (rows sorted by VFF), log-linear."""
    for (v0, b0), (v1, b1) in zip(rows, rows[1:]):
        if b0 >= level > b1:
            f = (b0 - level) / (b0 - b1)
            return 10 ** (math.log10(v0) + f * (math.log10(v1) - math.log10(v0)))
    return None


def fmt(v, spec=".3g"):
    return "–" if v is None else format(v, spec)


def orbit(runs):
    print("| run | rigid / springy / C / S | agree with Fig. 4.10 (×100) | VFF at 175° "
          "(K = 10, 16, 32) | VFF at 90° (K = 10, 16, 32) | half-turns: max, cases > 1 | "
          "t_sb against σ = 1/128, same method (median, cases) |")
    print("|---|---|---|---|---|---|---|")
    for label, d in runs:
        counts = [d.filter(pl.col("orbit_class") == c).height for c in ("rigid", "springy", "C")]
        counts.append(d.filter(pl.col("orbit_class").is_in(["S", "complex"])).height)
        agree = sum(bent(c) == bent(thesis_class(v)) for c, v in zip(d["orbit_class"], d["VFF"]))
        c175, c90 = [], []
        for k in sorted(set(d["K"])):
            g = d.filter(pl.col("K") == k).sort("VFF")
            rows = list(zip(g["VFF"], g["min_beta_deg"]))
            c175.append(fmt(crossing(rows, 175.0)))
            c90.append(fmt(crossing(rows, 90.0)))
        turns = d["tumbling_half_turns"]
        tsb = "–"
        # t_sb against the same method's σ = 1/128 row (the method: the label's first word)
        first = next((r for lab, r in runs
                      if lab.split()[0] == label.split()[0] and "1/128" in lab), None)
        if first is not None and "1/128" not in label:
            j = first.join(d, on=["K", "Kb"], suffix="_b").filter(
                pl.col("t_sb").is_not_null() & pl.col("t_sb_b").is_not_null())
            if j.height:
                rel = ((j["t_sb_b"] - j["t_sb"]) / j["t_sb"]).median()
                tsb = f"{rel:+.1%} ({j.height})"
        print(f"| {label} | {' / '.join(map(str, counts))} | {agree} of {d.height} | "
              f"{', '.join(c175)} | {', '.join(c90)} | {turns.max()}, "
              f"{(turns > 1).sum()} | {tsb} |")


def two(runs):
    keys = ["L", "K", "Kb"]
    labels = [label for label, _ in runs]
    print("| L | K | Kb | " + " | ".join(f"{x}: f1 / f2 class, half-turns, t_sb" for x in labels)
          + " |")
    print("|---|---|---|" + "---|" * len(runs))
    base = runs[0][1].sort(keys)
    for r in base.iter_rows(named=True):
        cells = []
        for _, d in runs:
            m = d.filter((pl.col("L") == r["L"]) & (pl.col("K") == r["K"])
                         & ((pl.col("Kb") - r["Kb"]).abs() < 1e-12))
            if m.height == 0:
                cells.append("–")
                continue
            x = m.row(0, named=True)
            cells.append(f"{x['f1_orbit_class']} / {x['f2_orbit_class']}, "
                         f"{x['f1_tumbling_half_turns']} / {x['f2_tumbling_half_turns']}, "
                         f"{fmt(x['f1_t_sb'])} / {fmt(x['f2_t_sb'])}")
        print(f"| {r['L']:g} | {r['K']:g} | {r['Kb']:g} | " + " | ".join(cells) + " |")


def membrane(runs):
    keys = ["L", "Hy", "Kb"]
    labels = [label for label, _ in runs]
    print("| L | Hy | Kb | " + " | ".join(f"{x}: flow-rate ratio" for x in labels) + " |")
    print("|---|---|---|" + "---|" * len(runs))
    base = runs[0][1].sort(keys)
    for r in base.iter_rows(named=True):
        cells = []
        for i, (_, d) in enumerate(runs):
            m = d.filter((pl.col("L") == r["L"]) & (pl.col("Hy") == r["Hy"])
                         & ((pl.col("Kb") - r["Kb"]).abs() < 1e-12))
            if m.height == 0:
                cells.append("–")
                continue
            q = m["flow_rate_ratio"][0]
            change = "" if i == 0 else f" ({q - r['flow_rate_ratio']:+.4f})"
            cells.append(f"{q:.4f}{change}")
        print(f"| {r['L']:g} | {r['Hy']:g} | {r['Kb']:g} | " + " | ".join(cells) + " |")


def main(argv):
    if len(argv) < 2 or argv[0] not in ("orbit", "two", "membrane"):
        sys.exit(__doc__)
    runs = []
    for a in argv[1:]:
        label, _, spec = a.partition("::")
        runs.append((label, load(spec)))
    {"orbit": orbit, "two": two, "membrane": membrane}[argv[0]](runs)


if __name__ == "__main__":
    main(sys.argv[1:])
