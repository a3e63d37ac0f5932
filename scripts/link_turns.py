#!/usr/bin/env python3
"""Point-scale kinks of the two-filament campaign's soft L = 0.3 pairs.

usage: scripts/link_turns.py IBSWEEP_BIN [--md OUT.md]

Runs K = 32, L = 0.3 cases at sweeps/two_filaments_no_bend_filter.toml's settings (Kb = 2.5e-4 at the
campaign's c = 0.26 and at c = 0.38, where it is unstable; Kb = 1e-3 and 1e-2 at c = 0.26),
and the softest one with the spacing filter off, at 2σ and 8σ, and with the bend filter at 4σ, to
t = 2 with `--fields vtk` every 0.25, and reads each snapshot's body points
(fields/bodies_t*.vtp). For each filament it prints the largest turn between two adjacent
links (degrees; 0 on a straight line, 180 where a link folds back onto its neighbour) and how
many vertices turn by more than 30°; a second table gives each run's half-turns, min beta and
max length error. A turn that large between links 0.26σ long is a kink far below the
Gaussian's width σ, where the fluid cannot move neighbouring points apart.
"""
import math
import subprocess
import sys
import tempfile
from pathlib import Path

import polars as pl
from run_tables import body_snapshots, emit, take_md

SETTINGS = ["bending_trapezoid=true", "N=0", "contact_range=0", "contact_gap=1", "L=0.3",
            "D=0.33", "K=32", "t_end=2"]
# (Kb, c, extra settings): the campaign's most-tumbling case at its c and at c = 0.38, two
# stiffer ones, then the softest with the spacing filter off, at 2σ and 8σ, and the bend filter
CASES = [(2.5e-4, 0.26, []), (2.5e-4, 0.38, []), (1e-3, 0.26, []), (1e-2, 0.26, []),
         (2.5e-4, 0.26, ["spacing_filter=0"]), (2.5e-4, 0.26, ["spacing_filter=2"]),
         (2.5e-4, 0.26, ["spacing_filter=8"]),
         (2.5e-4, 0.26, ["bend_filter=4"]), (2.5e-4, 0.38, ["bend_filter=4"]),
         (1e-3, 0.26, ["bend_filter=4"])]
BIG = 30.0


def turns(points):
    """The turn between each pair of adjacent links of a polyline, degrees."""
    links = [(b[0] - a[0], b[1] - a[1]) for a, b in zip(points, points[1:])]
    out = []
    for (ax, ay), (bx, by) in zip(links, links[1:]):
        c = (ax * bx + ay * by) / (math.hypot(ax, ay) * math.hypot(bx, by))
        out.append(math.degrees(math.acos(max(-1.0, min(1.0, c)))))
    return out


def snapshots(folder):
    """(t, [points of filament 1, points of filament 2]) for each bodies snapshot."""
    for t, pts in body_snapshots(folder):
        n = len(pts) // 2
        yield t, [pts[:n], pts[n:]]


def main():
    args = sys.argv[1:]
    md, args = take_md(args)
    if len(args) != 1:
        sys.exit(__doc__)
    binary = args[0]
    lines = ["| Kb | c | filters | t | f1 largest turn (°) | f1 vertices > 30° | "
             "f2 largest turn (°) | f2 vertices > 30° |", "|---|---|---|---|---|---|---|---|"]
    runs = ["| Kb | c | filters | status | half-turns f1/f2 | min β f1/f2 (°) | "
            "max length error f1/f2 (%) |", "|---|---|---|---|---|---|---|"]
    notes = []
    with tempfile.TemporaryDirectory() as tmp:
        for i, (kb, c, extra) in enumerate(CASES):
            label = ", ".join(extra) or "default (spacing 4σ)"
            out = Path(tmp) / f"run{i}"
            cmd = [binary, "case", "two_filaments_shear", "--threads", "2", "--out", str(out),
                   "--fields", "vtk", "--field-interval", "0.25"]
            for s in SETTINGS + [f"Kb={kb}", f"point_spacing={c}"] + extra:
                cmd += ["--set", s]
            run = subprocess.run(cmd, capture_output=True, text=True)
            if run.returncode != 0:
                said = (run.stdout + run.stderr).splitlines()
                last = [x for x in said if "unstable" in x] or said[-1:]
                notes.append(f"Kb = {kb}, c = {c}, {label}: "
                             f"{last[0] if last else run.returncode}")
            row = pl.read_parquet(out / "summary.parquet").row(0, named=True)
            both = lambda k, f: "/".join("–" if row[f"f{j}_{k}"] is None
                                         else f.format(row[f"f{j}_{k}"]) for j in (1, 2))
            runs.append(f"| {kb:g} | {c} | {label} | {row['status']} | "
                        f"{both('tumbling_half_turns', '{}')} | {both('min_beta_deg', '{:.1f}')}"
                        f" | {both('max_length_error_pct', '{:.2f}')} |")
            for t, bodies in snapshots(out):
                if t < 0.99 or abs(t * 2 - round(t * 2)) > 1e-6:
                    continue
                cells = []
                for pts in bodies:
                    tu = turns(pts)
                    cells += [f"{max(tu):.0f}", str(sum(a > BIG for a in tu))]
                lines.append(f"| {kb:g} | {c} | {label} | {t:.2f} | " + " | ".join(cells) + " |")
    text = "\n".join(lines) + "\n\n" + "\n".join(runs) + "\n"
    if notes:
        text += "\n" + "\n".join(f"* {n}" for n in notes) + "\n"
    emit(text, md)


if __name__ == "__main__":
    main()
