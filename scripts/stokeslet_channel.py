"""IB `stokes` against `stokeslet` with walls in the same channel (issue 34): min β, orbit
class and max |Δθ(t)| per case, and the stokeslet's dt → 0 (Richardson, first order).

usage: python3 scripts/stokeslet_channel.py IB_CAMPAIGN STOKESLET_CAMPAIGN [--md OUT.md]
Both are `ibsweep run` output folders (summary.parquet and cases/<id>/timeseries.parquet) of
results/stokeslet/channel_ib.toml and channel_stokeslet.toml."""
import os
import sys

import polars as pl

KEYS = ["Kb", "Ly"]


def summary(folder):
    d = pl.read_parquet(os.path.join(folder, "summary.parquet"))
    return d.filter(pl.col("status") == "done")


def theta(folder, case_id):
    t = pl.read_parquet(os.path.join(folder, "cases", case_id, "timeseries.parquet"))
    return dict(zip([round(x, 6) for x in t["t"].to_list()], t["theta_deg"].to_list()))


def max_dtheta(a, b):
    common = sorted(set(a) & set(b))
    return max(abs(a[t] - b[t]) for t in common) if common else float("nan")


def main(argv):
    if len(argv) < 2:
        sys.exit(__doc__)
    ib_dir, sk_dir = argv[0], argv[1]
    ib, sk = summary(ib_dir), summary(sk_dir)
    out = ["| VFF | Ly | stokeslet min β, dt = 5e-4 | 2.5e-4 | dt → 0 | class |",
           "|---|---|---|---|---|---|"]
    limit = {}
    for key, g in sorted(sk.group_by(KEYS), key=lambda kg: (kg[0][1], -kg[0][0])):
        kb, ly = key
        b = {round(r["dt"], 8): r for r in g.iter_rows(named=True)}
        b1, b2 = b[5e-4]["min_beta_deg"], b[2.5e-4]["min_beta_deg"]
        limit[(kb, ly)] = (2 * b2 - b1, b[5e-4])
        out.append(f"| {0.16 / kb:.0f} | {ly} | {b1:.2f} | {b2:.2f} | {2 * b2 - b1:.2f} | "
                   f"{b[5e-4]['orbit_class']} |")
    out += ["", "| VFF | Ly | IB grid (σ/h) | IB min β | class | stokeslet (dt 5e-4) | Δ | "
            "stokeslet dt → 0 | Δ | class | max abs Δθ(t) |",
            "|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in sorted(ib.iter_rows(named=True), key=lambda r: (r["Ly"], -r["Kb"], r["nx"])):
        lim, s = limit[(r["Kb"], r["Ly"])]
        dth = max_dtheta(theta(ib_dir, r["case_id"]), theta(sk_dir, s["case_id"]))
        ratio = (1.0 / 128) / (2.0 / r["nx"])
        out.append(
            f"| {0.16 / r['Kb']:.0f} | {r['Ly']} | {r['nx']}×{r['ny']} ({ratio:g}) | "
            f"{r['min_beta_deg']:.2f} | {r['orbit_class']} | {s['min_beta_deg']:.2f} | "
            f"{r['min_beta_deg'] - s['min_beta_deg']:+.2f} | {lim:.2f} | "
            f"{r['min_beta_deg'] - lim:+.2f} | {s['orbit_class']} | {dth:.2f}° |")
    text = "\n".join(out) + "\n"
    print(text)
    if "--md" in argv:
        with open(argv[argv.index("--md") + 1], "w") as f:
            f.write(text)


if __name__ == "__main__":
    main(sys.argv[1:])
