#!/usr/bin/env python3
"""The campaigns converged in every knob (issue 33) against the committed defaults.

usage: scripts/every_knob_table.py two   BASE NEW [--labels B,N] [--md OUT.md]
       scripts/every_knob_table.py orbit BASE NEW [--labels B,N] [--md OUT.md]
       scripts/every_knob_table.py membrane BASE NEW [--labels B,N] [--md OUT.md]

--labels names BASE and NEW in the headers (default "committed,every knob").

BASE and NEW are `ibsweep run` folders or summary .parquet files (as scripts/run_tables.py
reads them); cases are matched on their swept parameters (L, K, Kb), not their ids, since the
two differ in N, the bending sum, the contact law and (two filaments, L = 0.3) D. Prints
Markdown:
- two: per L and filament, the orbit-class counts of each, how many cases keep their class,
  the half-turns (largest, cases above one), the median and largest |Δ min β| and the median
  |Δ t_sb|/t_sb, the pairs flagged `bodies_touched`, and the summed wall seconds;
- orbit: the class counts and the agreement with Fig. 4.10 (scripts/sigma_table.py), how many
  cases keep their class, |Δ min β| and |Δ t_sb|/t_sb, and the summed wall seconds;
- membrane (matched on L, Hy, Kb): per Hy and Kb, the factor by which NEW's narrow gap carries
  more of the flow than BASE's (the flow-rate ratio Q_bottom/Q_top of NEW over BASE's below
  Hy = 0.5, BASE's over NEW's above, NEW over BASE at Hy = 0.5) at each L, and the % length
  change of both (median over L).
"""
import statistics
import sys

import polars as pl

from run_tables import emit, read_summary, take_md
from sigma_table import class_counts

B, N = "committed", "every knob"  # the tables' names for BASE and NEW (--labels)
CLASSES = ("rigid", "springy", "C", "S", "complex")


def matched(base, new, keys):
    b = read_summary(base).filter(pl.col("status") == "done")
    n = read_summary(new).filter(pl.col("status") == "done")
    return b, n, b.join(n, on=keys, suffix="_new")


def counts(classes):
    return " / ".join(str(list(classes).count(c)) for c in CLASSES)


def rel(a, b):
    return [abs(y - x) / abs(x) for x, y in zip(a, b) if x is not None and y is not None and x]


def diffs(a, b):
    return [abs(y - x) for x, y in zip(a, b) if x is not None and y is not None]


def med(v):
    return f"{statistics.median(v):.3g}" if v else "–"


def top(v):
    return f"{max(v):.3g}" if v else "–"


def two(base, new):
    b, n, j = matched(base, new, ["L", "K", "Kb"])
    rows = [f"| L | filament | classes rigid / springy / C / S / complex: {B} → {N} "
            f"| same class | half-turns max, cases > 1: {B} → {N} "
            "| |Δ min β| median, max (°) | |Δ t_sb|/t_sb median | touched | wall s, summed |",
            "|---|---|---|---|---|---|---|---|---|"]
    for length in sorted(j["L"].unique()):
        s = j.filter(pl.col("L") == length)
        for f in ("f1", "f2"):
            c0, c1 = s[f"{f}_orbit_class"], s[f"{f}_orbit_class_new"]
            h0, h1 = s[f"{f}_tumbling_half_turns"], s[f"{f}_tumbling_half_turns_new"]
            same = sum(x == y for x, y in zip(c0, c1))
            beta = diffs(s[f"{f}_min_beta_deg"], s[f"{f}_min_beta_deg_new"])
            tsb = rel(s[f"{f}_t_sb"], s[f"{f}_t_sb_new"])
            touched = (f"{s['bodies_touched'].sum()} → {s['bodies_touched_new'].sum()}"
                       if f == "f1" else "")
            wall = (f"{s['wall_seconds'].sum():.0f} → {s['wall_seconds_new'].sum():.0f}"
                    if f == "f1" else "")
            rows.append(
                f"| {length:g} | {f} | {counts(c0)} → {counts(c1)} | {same} / {s.height} | "
                f"{h0.max()}, {(h0 > 1).sum()} → {h1.max()}, {(h1 > 1).sum()} | "
                f"{med(beta)}, {top(beta)} | {med(tsb)} | {touched} | {wall} |")
    rows.append("")
    rows.append(f"Cases matched: {j.height} ({B} {b.height} done, {N} {n.height} "
                f"done). Wall seconds are each case's own (`wall_seconds`), summed.")
    return "\n".join(rows) + "\n"


def orbit(base, new):
    b, n, j = matched(base, new, ["L", "K", "Kb"])
    (c0, a0), (c1, a1) = class_counts(b), class_counts(n)
    same = sum(x == y for x, y in zip(j["orbit_class"], j["orbit_class_new"]))
    beta = diffs(j["min_beta_deg"], j["min_beta_deg_new"])
    tsb = rel(j["t_sb"], j["t_sb_new"])
    rows = ["| campaign | rigid / springy / C / S + complex | agree with Fig. 4.10 | "
            "wall s, summed |", "|---|---|---|---|",
            f"| {B} | {' / '.join(map(str, c0))} | {a0} / {b.height} | "
            f"{b['wall_seconds'].sum():.0f} |",
            f"| {N} | {' / '.join(map(str, c1))} | {a1} / {n.height} | "
            f"{n['wall_seconds'].sum():.0f} |", "",
            f"Same class in {same} of {j.height} cases; |Δ min β| median {med(beta)}°, largest "
            f"{top(beta)}°; |Δ t_sb|/t_sb median {med(tsb)}, largest {top(tsb)}.", ""]
    changed = j.filter(pl.col("orbit_class") != pl.col("orbit_class_new"))
    if changed.height:
        rows.append(f"| K | Kb | VFF | {B}: class, min β | {N}: class, min β |")
        rows.append("|---|---|---|---|---|")
        for r in changed.sort("VFF").iter_rows(named=True):
            rows.append(f"| {r['K']:g} | {r['Kb']:g} | {r['VFF']:.4g} | {r['orbit_class']}, "
                        f"{r['min_beta_deg']:.2f}° | {r['orbit_class_new']}, "
                        f"{r['min_beta_deg_new']:.2f}° |")
    return "\n".join(rows) + "\n"


def narrow_factor(hy, base_ratio, new_ratio):
    """By how much NEW's narrow gap carries more of the flow than BASE's: the flow-rate ratio
    Q_bottom/Q_top of NEW over BASE's below Hy = 0.5, BASE's over NEW's above."""
    return base_ratio / new_ratio if hy > 0.5 else new_ratio / base_ratio


def membrane(base, new):
    b, n, j = matched(base, new, ["L", "Hy", "Kb"])
    lengths = sorted(j["L"].unique())
    rows = ["| Hy | Kb | " + " | ".join(f"factor, L = {x:g}" for x in lengths)
            + f" | % length change, median over L: {B} → {N} |",
            "|---|---|" + "---|" * len(lengths) + "---|"]
    for hy in sorted(j["Hy"].unique()):
        for kb in sorted(j["Kb"].unique()):
            s = j.filter((pl.col("Hy") == hy) & (pl.col("Kb") == kb)).sort("L")
            cells = [f"{narrow_factor(hy, r['flow_rate_ratio'], r['flow_rate_ratio_new']):.3f}"
                     for r in s.iter_rows(named=True)]
            rows.append(f"| {hy:g} | {kb:g} | " + " | ".join(cells) + " | "
                        f"{med(list(s['length_change_pct']))} → "
                        f"{med(list(s['length_change_pct_new']))} |")
    factors = [narrow_factor(r["Hy"], r["flow_rate_ratio"], r["flow_rate_ratio_new"])
               for r in j.filter(pl.col("Hy") != 0.5).iter_rows(named=True)]
    rows += ["", f"Cases matched: {j.height} ({B} {b.height} done, {N} {n.height} done). Away "
             f"from Hy = 0.5 the factor runs from {min(factors):.3f} to {max(factors):.3f}, "
             f"median {statistics.median(factors):.3f}. Wall seconds summed: "
             f"{b['wall_seconds'].sum():.0f} → {n['wall_seconds'].sum():.0f}."]
    return "\n".join(rows) + "\n"


def main(argv):
    md, argv = take_md(argv)
    global B, N
    if "--labels" in argv:
        i = argv.index("--labels")
        B, N = argv[i + 1].split(",")
        argv = argv[:i] + argv[i + 2:]
    modes = {"two": two, "orbit": orbit, "membrane": membrane}
    if len(argv) != 3 or argv[0] not in modes:
        sys.exit(__doc__)
    emit(modes[argv[0]](argv[1], argv[2]), md)


if __name__ == "__main__":
    main(sys.argv[1:])
