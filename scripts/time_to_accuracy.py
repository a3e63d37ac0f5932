#!/usr/bin/env python3
"""Time to accuracy of the scene defaults against the thesis's numerical settings (issue 14).

usage: time_to_accuracy.py THESIS_SUMMARY DEFAULTS_SUMMARY CONVERGE_PARQUET

THESIS_SUMMARY and DEFAULTS_SUMMARY are campaign summaries (folders or .parquet files, each
optionally `@KEY=VALUE` to keep one setting, e.g. `runs/x@dt=2e-5`) of the same cases run at
the thesis's settings and at the scene defaults; CONVERGE_PARQUET is
`ibsweep converge`'s long table for those cases, whose finest level is the reference, or a
campaign summary that is itself the reference (a converged run of the same cases). Cases
pair on the swept parameters the reference's labels name (K, Kb; L; Hy), and the observables are those
the reference has (the orbit map's six, or each filament's, or the membrane's ratio). For every observable it prints each
run's value, the reference, and each run's error against it (as a Markdown table); then
the ratio of their CPU seconds (the summaries' wall_seconds of single-thread runs). A thesis
case missing from the reference is left out (with a note on stderr).
"""
import sys

import polars as pl

from run_tables import read_summary

OBSERVABLES = ["flow_rate_ratio", "tumbling_half_turns", "orbit_class", "t_sb", "full_rotations",
               "min_beta_deg", "contraction"]


def summary(path):
    """A campaign folder or summary file; `PATH@KEY=VALUE` keeps the rows where KEY = VALUE
    (for example one dt of a folder that swept it)."""
    return read_summary(path)


def reference(path):
    """`ibsweep converge`'s long table, or a campaign summary (`@KEY=VALUE` allowed) taken as
    the reference itself: one level, its cases labelled by the swept K, Kb (and L, Hy)."""
    if path.endswith(".parquet") and "@" not in path:
        d = pl.read_parquet(path)
        if "observable" in d.columns:
            return d
    d = summary(path)
    keys = [k for k in ("K", "Kb", "L", "Hy") if k in d.columns and d[k].n_unique() > 1]
    rows = []
    for r in d.iter_rows(named=True):
        for obs in OBSERVABLES:
            if obs in r and r[obs] is not None:
                cls = isinstance(r[obs], str)
                rows.append({"case_id": r["case_id"], "label": label(r, keys), "level": 0,
                             "nx": r["nx"], "ny": r["ny"], "observable": obs,
                             "value": None if cls else float(r[obs]),
                             "class": r[obs] if cls else None})
    return pl.DataFrame(rows, schema={"case_id": pl.String, "label": pl.String,
                                      "level": pl.Int64, "nx": pl.Int64, "ny": pl.Int64,
                                      "observable": pl.String, "value": pl.Float64,
                                      "class": pl.String})


def label(row, keys):
    return " ".join(f"{k}={row[k]:g}" for k in keys)


def main():
    args = sys.argv[1:]
    if len(args) != 3:
        sys.exit(__doc__)
    thesis, defaults = summary(args[0]), summary(args[1])
    conv = reference(args[2])
    finest = conv["level"].max()
    ref = conv.filter(pl.col("level") == finest)
    ref_grid = f"{ref['nx'][0]}x{ref['ny'][0]}"
    rows = []
    # the converge labels name the campaign's swept axes, e.g. "K=16 Kb=0.01 L=0.2"
    keys = [part.split("=")[0] for part in ref["label"][0].split()]
    for t in thesis.iter_rows(named=True):
        match = pl.lit(True)
        for k in keys:
            match = match & (pl.col(k) == t[k])
        d = defaults.filter(match)
        if d.height != 1:
            sys.exit(f"no single default-settings case for {label(t, keys)}")
        d = d.row(0, named=True)
        lab = label(t, keys)
        r = ref.filter(pl.col("label") == lab)
        if r.height == 0:
            print(f"(case {lab} is not in {args[2]}: left out)", file=sys.stderr)
            continue
        names = [o for o in OBSERVABLES if o in set(r["observable"])] or sorted(set(r["observable"]))
        for obs in names:
            rr = r.filter(pl.col("observable") == obs)
            cls = obs.endswith("orbit_class")
            refv = (rr["class"][0] if cls else rr["value"][0]) if rr.height else None
            rows.append((lab, obs, t.get(obs), d.get(obs), refv))
        rows.append((lab, "cpu_seconds", t["wall_seconds"], d["wall_seconds"], None))
    if not rows:
        sys.exit(f"no thesis case is in {args[2]} (its labels: {sorted(set(ref['label']))[:4]} …)")
    print(f"| case | observable | thesis settings | defaults | reference ({ref_grid}) |"
          " thesis error | defaults error |")
    print("|---|---|---|---|---|---|---|")

    def err(v, refv):
        if v is None or refv is None:
            return "–" if v == refv else "n/a"
        if isinstance(v, str):
            return "same" if v == refv else "differs"
        return f"{abs(v - refv):.4g}"

    def fmt(v):
        return "–" if v is None else (v if isinstance(v, str) else f"{v:.4g}")

    for lab, obs, tv, dv, refv in rows:
        e1 = "" if obs == "cpu_seconds" else err(tv, refv)
        e2 = "" if obs == "cpu_seconds" else err(dv, refv)
        print(f"| {lab} | {obs} | {fmt(tv)} | {fmt(dv)} | {fmt(refv)} | {e1} | {e2} |")
    t_cpu = sum(r[2] for r in rows if r[1] == "cpu_seconds")
    d_cpu = sum(r[3] for r in rows if r[1] == "cpu_seconds")
    print()
    n = sum(1 for r in rows if r[1] == "cpu_seconds")
    print(f"CPU seconds over {n} cases: thesis settings {t_cpu:.1f}, defaults {d_cpu:.1f}: "
          f"ratio {t_cpu / d_cpu:.1f}")


if __name__ == "__main__":
    main()
