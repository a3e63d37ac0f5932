"""Whole-campaign agreement of two schemes (issue 14 item 1): join two summaries of the same
sweep run with different `scheme`/`dt` on the physical parameters and judge every campaign
observable against the tolerances `ibsweep converge` uses (tumbling ±1 half-turn, orbit
class unchanged in ≥ 90 % of cases, t_sb ±5 %), plus the spread of the numeric ones.

usage: python3 scripts/scheme_agreement.py REFERENCE SUMMARY [--md OUT.md]
REFERENCE and SUMMARY are summary.parquet files (or campaign folders holding one)."""
import os
import sys

import polars as pl

PARAMS = ["K", "Kb", "L", "D", "Re", "Hy", "nx", "ny", "N"]
CLASSES = "orbit_class"
COUNTS = "tumbling_half_turns"
NUMERIC = ["full_rotations", "min_beta_deg", "contraction", "t_sb", "x_displacement",
           "final_separation", "min_body_gap", "ratio"]


def read(path):
    if os.path.isdir(path):
        path = os.path.join(path, "summary.parquet")
    return pl.read_parquet(path).filter(pl.col("status") == "done")


def columns(d, stem):
    return [c for c in d.columns if c == stem or c.endswith("_" + stem)]


def main(argv):
    if len(argv) < 2:
        sys.exit(__doc__)
    ref, other = read(argv[0]), read(argv[1])
    md = argv[argv.index("--md") + 1] if "--md" in argv else None
    if set(ref["scene"]) != set(other["scene"]):
        sys.exit(f"different scenes: {set(ref['scene'])} and {set(other['scene'])}")
    # every physical and grid parameter both have, so a pair differs only in scheme and dt
    keys = [p for p in PARAMS if p in ref.columns and p in other.columns]
    j = ref.join(other, on=keys, suffix="__b")
    if j.height == 0:
        sys.exit(f"no case of {argv[1]} has the {', '.join(keys)} of a case of {argv[0]}")
    keys = [p for p in keys if j[p].n_unique() > 1]
    a_desc = f"{ref['scheme'][0]} dt={ref['dt'][0]} {ref['nx'][0]}x{ref['ny'][0]}"
    b_desc = f"{other['scheme'][0]} dt={other['dt'][0]} {other['nx'][0]}x{other['ny'][0]}"
    out = [f"# {b_desc} against {a_desc}", "",
           f"{j.height} cases paired on {', '.join(keys)} "
           f"({ref.height} and {other.height} done).", "",
           "| observable | tolerance | measured | meets |", "|---|---|---|---|"]
    for c in columns(ref, CLASSES):
        same = (j[c] == j[c + "__b"]).sum()
        frac = same / j.height
        out.append(f"| {c} | ≥ 90 % unchanged | {100 * frac:.1f} % ({same}/{j.height}) | "
                   f"{'yes' if frac >= 0.9 else '**no**'} |")
    for c in columns(ref, COUNTS):
        diff = (j[c + "__b"] - j[c]).abs()
        out.append(f"| {c} | ± 1 | max {diff.max()} ({(diff > 1).sum()} cases beyond) | "
                   f"{'yes' if diff.max() <= 1 else '**no**'} |")
    for c in columns(ref, "t_sb"):
        both = j.filter(pl.col(c).is_not_null() & pl.col(c + "__b").is_not_null())
        if both.height:
            rel = ((both[c + "__b"] - both[c]) / both[c]).abs()
            out.append(f"| {c} | ± 5 % | max {100 * rel.max():.1f} %, median "
                       f"{100 * rel.median():.1f} % ({both.height} cases) | "
                       f"{'yes' if rel.max() <= 0.05 else '**no**'} |")
    out += ["", "| numeric observable | median abs. difference | max abs. difference | "
            "median relative | cases |", "|---|---|---|---|---|"]
    for stem in NUMERIC:
        for c in columns(ref, stem):
            if c + "__b" not in j.columns or j[c].dtype not in (pl.Float64, pl.Int64):
                continue
            both = j.filter(pl.col(c).is_not_null() & pl.col(c + "__b").is_not_null())
            if not both.height:
                continue
            diff = (both[c + "__b"] - both[c]).abs()
            scale = both[c].abs().clip(lower_bound=1e-12)
            out.append(f"| {c} | {diff.median():.4g} | {diff.max():.4g} | "
                       f"{100 * (diff / scale).median():.2f} % | {both.height} |")
    wa, wb = j["wall_seconds"].sum(), j["wall_seconds__b"].sum()
    out += ["", f"Case wall time: {wa:.0f} s against {wb:.0f} s summed "
            f"(ratio {wb / wa:.2f}; the summaries' own wall_seconds, comparable only if both "
            f"campaigns ran under the same load); GMRES mean per step "
            f"{j['gmres_iterations_mean'].mean():.2f} against "
            f"{j['gmres_iterations_mean__b'].mean():.2f}."]
    text = "\n".join(out) + "\n"
    print(text)
    if md:
        with open(md, "w") as f:
            f.write(text)


if __name__ == "__main__":
    main(sys.argv[1:])
