#!/usr/bin/env python3
"""Largest link-length error ε per campaign, against the physical strain estimate (issue 20).

usage: scripts/length_errors.py LABEL=SUMMARY [LABEL=SUMMARY ...]

SUMMARY is a campaign folder (its summary.parquet is read) or a summary .parquet file. For each
it prints one Markdown row: cases, median / max of the case's largest ε (eq. 4.23, %, over all
filaments), cases above 2 %, and — for the shear scenes, which have a closed-form estimate —
the largest ratio of ε to ε_rod = 2·K·L/(Re·Ks) (a 2D rod in shear: tension ≤ μ·K·L, ε ≈ twice
the strain) and the cases where ε exceeds 2·ε_rod.
"""
import os
import sys

import pyarrow.parquet as pq

SHEAR = {"free_filament_shear", "two_filaments_shear", "diatom_shear"}


def rows(path):
    if os.path.isdir(path):
        path = os.path.join(path, "summary.parquet")
    return pq.read_table(path).to_pylist()


def eps_of(r):
    cols = [k for k in r if k.endswith("max_length_error_pct") and r[k] is not None]
    return max(r[k] for k in cols) if cols else None


def main(args):
    print("| campaign | cases | median / max ε % | cases > 2 % | largest ε / ε_rod | cases > 2·ε_rod |")
    print("|---|---|---|---|---|---|")
    for arg in args:
        label, path = arg.split("=", 1)
        rs = [r for r in rows(path) if r.get("status") in ("done", None)]
        eps = sorted(e for e in (eps_of(r) for r in rs) if e is not None)
        if not eps:
            print(f"| {label} | {len(rs)} | — | — | — | — |")
            continue
        med = eps[len(eps) // 2] if len(eps) % 2 else 0.5 * (eps[len(eps) // 2 - 1] + eps[len(eps) // 2])
        over2 = sum(e > 2.0 for e in eps)
        ratio, over = "—", "—"
        if rs[0].get("scene") in SHEAR:
            rat = []
            for r in rs:
                e = eps_of(r)
                if e is None:
                    continue
                est = 100 * 2 * r["K"] * r["L"] / (r["Re"] * r["Ks"])
                rat.append(e / est)
            ratio = f"{max(rat):.2f}"
            over = str(sum(x > 2 for x in rat))
        print(f"| {label} | {len(eps)} | {med:.2f} / {eps[-1]:.2f} | {over2} | {ratio} | {over} |")


if __name__ == "__main__":
    if len(sys.argv) < 2:
        print(__doc__)
        sys.exit(2)
    main(sys.argv[1:])
