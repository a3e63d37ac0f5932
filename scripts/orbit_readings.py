#!/usr/bin/env python3
"""Orbit map side by side for several runs of the same K × Kb grid (issue: discrete modes).

usage: scripts/orbit_readings.py LABEL=RUN_DIR [LABEL=RUN_DIR ...] [--seed-axis]

Prints a Markdown table: K, Kb, VFF, then for each run its class, min β (along the
filament), contraction and tumbling half-turns, plus the thesis's class from its Fig. 4.10
boundaries (0.16 / 1.31 / 10.67) read as written and multiplied by 100 (= 1/Re² at Re = 0.1),
and a summary of class counts and the largest length error per run.
"""
import glob
import sys

import pyarrow.parquet as pq


def load(run):
    rows = {}
    for f in glob.glob(f"{run}/cases/*/summary.parquet"):
        t = pq.read_table(f).to_pylist()[0]
        if t.get("status") != "done":
            continue
        key = (t["K"], t["Kb"])
        rows[key] = t
    return rows


def thesis_class(vff, scale):
    b = [0.16 * scale, 1.31 * scale, 10.67 * scale]
    return "rigid" if vff < b[0] else "springy" if vff < b[1] else "C" if vff < b[2] else "complex"


def main():
    runs = [a.split("=", 1) for a in sys.argv[1:] if "=" in a]
    data = [(label, load(path)) for label, path in runs]
    keys = sorted(set().union(*[d.keys() for _, d in data]))
    head = ["K", "Kb", "VFF", "thesis as written", "thesis ×100"]
    for label, _ in data:
        head.append(f"{label}: class, min β°, contraction, half-turns")
    print("| " + " | ".join(head) + " |")
    print("|" + "---|" * len(head))
    for k in keys:
        first = next(d[k] for _, d in data if k in d)
        vff = first["VFF"]
        cells = [f"{k[0]:g}", f"{k[1]:g}", f"{vff:.3g}", thesis_class(vff, 1), thesis_class(vff, 100)]
        for _, d in data:
            r = d.get(k)
            cells.append(
                "—" if r is None else
                f"{r['orbit_class']}, {r['min_beta_deg']:.1f}, {r['contraction']:.3f}, {r['tumbling_half_turns']}"
            )
        print("| " + " | ".join(cells) + " |")
    print()
    print("Agreement with the thesis's classes (C and S count as one bent class):")
    print()
    print("| run | as written | ×100 |")
    print("|---|---|---|")
    bent = lambda c: "C" if c in ("C", "S") else c
    for label, d in data:
        agree = [sum(bent(r["orbit_class"]) == thesis_class(r["VFF"], s) for r in d.values()) for s in (1, 100)]
        print(f"| {label} | {agree[0]} of {len(d)} | {agree[1]} of {len(d)} |")
    print()
    print("| run | cases | rigid | springy | C | S | complex | max length error % (median / max) |")
    print("|---|---|---|---|---|---|---|---|")
    for label, d in data:
        cls = [r["orbit_class"] for r in d.values()]
        errs = sorted(r["max_length_error_pct"] for r in d.values())
        med = errs[len(errs) // 2] if errs else float("nan")
        counts = [cls.count(c) for c in ["rigid", "springy", "C", "S", "complex"]]
        print(f"| {label} | {len(d)} | " + " | ".join(map(str, counts)) +
              f" | {med:.2f} / {max(errs) if errs else float('nan'):.2f} |")


if __name__ == "__main__":
    main()
