#!/usr/bin/env python3
"""Onsets along Kb per K from an exported campaign summary (CSV from `ibsweep export`).

usage: brackets.py SUMMARY.csv COLUMN THRESHOLD PRECISION [ORIGINAL_CASES]

THRESHOLD `-` takes COLUMN as a class column (e.g. orbit_class) as it is.
For each K: the Kb values sorted, the class `COLUMN >= THRESHOLD` at each, every place
where the class changes between neighbours (the bracket [a, b] of an onset) and its ratio
b/a. An onset counts as located when b/a <= 1 + PRECISION. A log-uniform Kb grid over the
same range that brackets *any* onset that tightly needs ceil(ln(max/min)/ln(1+P)) + 1
values per K. Prints a Markdown table and the totals.
"""
import csv
import math
import sys

path, column, precision = sys.argv[1], sys.argv[2], float(sys.argv[4])
categorical = sys.argv[3] == "-"
threshold = None if categorical else float(sys.argv[3])
rows = list(csv.DictReader(open(path)))
by_k = {}
for r in rows:
    if r.get("status") not in ("done", "unstable"):
        continue
    v = r[column]
    if v in ("", "NaN", "nan"):
        cls = "unstable"
    elif categorical:
        cls = v
    else:
        cls = "yes" if float(v) >= threshold else "no"
    by_k.setdefault(float(r["K"]), []).append((float(r["Kb"]), cls))
what = column if categorical else f"{column} >= {threshold}"
print(f"| K | cases on the line | onset bracket in Kb ({what} below / above) | b/a | located to {100*precision:.0f} % |")
print("|---|---|---|---|---|")
total = 0
uniform_total = 0
for k in sorted(by_k):
    line = sorted(by_k[k])
    total += len(line)
    lo, hi = line[0][0], line[-1][0]
    uniform_total += math.ceil(math.log(hi / lo) / math.log(1 + precision)) + 1
    changes = [(a, b) for (a, b) in zip(line, line[1:]) if a[1] != b[1]]
    if not changes:
        print(f"| {k:g} | {len(line)} | none in {lo:g} … {hi:g} (all {line[0][1]}) | – | – |")
    for a, b in changes:
        ratio = b[0] / a[0]
        ok = "yes" if ratio <= 1 + precision + 1e-12 else "no"
        print(f"| {k:g} | {len(line)} | {a[0]:.4g} ({a[1]}) – {b[0]:.4g} ({b[1]}) | {ratio:.3f} | {ok} |")
print()
print(f"cases: {total} in all (adaptive); a log-uniform Kb grid over the same range at ratio "
      f"{1+precision:g} needs {uniform_total} ({total/uniform_total:.2f} of it)")
