#!/usr/bin/env python3
"""Issue 33, the filter's literature branch: the N ladder of the inextensible filament
(results/inextensible/orbit_inextensible.toml) and how its orbit map compares with the
filtered default's and with Fig. 4.10.

usage: scripts/inextensible_table.py FILTERED RUN [RUN ...] [--md OUT.md]

FILTERED is the 42 cases with the default filter and springs under the same method
(results/stokeslet/orbit_sigma_channel.parquet@kernel_sigma=0.0078125); each RUN an
`ibsweep run` folder or summary of the inextensible map at some N (orbit_inextensible.toml,
and orbit_inextensible_below_guard.parquet for N = 26, 31), merged. Prints Markdown:
per N step, the largest and median |Δ min β| over the cases, the class and half-turn
changes; per case, min β / class / half-turns at each N and for the filtered filament.
"""
import sys

import polars as pl

from run_tables import emit, read_summary, take_md
from sigma_table import bent, thesis_class

KEYS = ["K", "Kb"]


def main(argv):
    md, argv = take_md(argv)
    filtered = read_summary(argv[1])
    run = pl.concat([read_summary(r) for r in argv[2:]], how="diagonal_relaxed")
    run = run.filter(pl.col("status") == "done")
    ns = sorted(set(run["N"]))
    level = {n: run.filter(pl.col("N") == n).sort(KEYS) for n in ns}
    out = ["| N step | ds/σ | cases | max \\|Δ min β\\| (°) | median (°) | class changes | "
           "half-turn changes |", "|---|---|---|---|---|---|---|"]
    for a, b in zip(ns, ns[1:]):
        j = level[a].join(level[b], on=KEYS, suffix="_b")
        d = (j["min_beta_deg"] - j["min_beta_deg_b"]).abs()
        cls = (j["orbit_class"] != j["orbit_class_b"]).sum()
        turns = (j["tumbling_half_turns"] != j["tumbling_half_turns_b"]).sum()
        ds = lambda n: 0.1 / (n - 1) / 0.0078125
        out.append(f"| {a} → {b} | {ds(a):.2f} → {ds(b):.2f} | {j.height} | {d.max():.2f} | "
                   f"{d.median():.2f} | {cls} | {turns} |")
    out += ["", "| model | rigid / springy / C / S+complex | agree with Fig. 4.10 (×100) | "
            "half-turns: max, cases > 1 |", "|---|---|---|---|"]
    rows = [(f"inextensible, N = {n}", level[n]) for n in ns]
    rows.append(("filtered springs (default), N = 26", filtered.sort(KEYS)))
    for label, d in rows:
        counts = [d.filter(pl.col("orbit_class") == c).height for c in ("rigid", "springy", "C")]
        counts.append(d.filter(pl.col("orbit_class").is_in(["S", "complex"])).height)
        agree = sum(bent(c) == bent(thesis_class(v)) for c, v in zip(d["orbit_class"], d["VFF"]))
        t = d["tumbling_half_turns"]
        out.append(f"| {label} | {' / '.join(map(str, counts))} | {agree} of {d.height} | "
                   f"{t.max()}, {(t > 1).sum()} |")
    head = "| K | Kb | VFF | " + " | ".join(f"N = {n}" for n in ns) + " | filtered (N = 26) |"
    out += ["", "Each cell: min β (°), class, half-turns.", "", head,
            "|" + "---|" * (4 + len(ns))]
    f = filtered.sort(KEYS)
    cell = lambda r: f"{r['min_beta_deg']:.1f}, {r['orbit_class']}, {r['tumbling_half_turns']}"
    for i, r in enumerate(level[ns[0]].iter_rows(named=True)):
        cells = [cell(level[n].row(i, named=True)) for n in ns]
        fr = f.filter((pl.col("K") == r["K"]) & (pl.col("Kb") == r["Kb"]))
        cells.append(cell(fr.row(0, named=True)) if fr.height else "–")
        out.append(f"| {r['K']:g} | {r['Kb']:g} | {r['VFF']:.3g} | " + " | ".join(cells) + " |")
    emit("\n".join(out) + "\n", md)


if __name__ == "__main__":
    main(sys.argv)
