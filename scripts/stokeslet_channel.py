"""IB `stokes` against `stokeslet` with walls in the same channel (issue 34): min β, orbit
class and max |Δθ(t)| per case, the stokeslet's dt → 0, the IB's h → 0 at fixed σ, and the
Ly ladder with its Ly → ∞ end; optionally the periodic length Lx at Ly = 4 against free space.

usage: python3 scripts/stokeslet_channel.py IB_CAMPAIGN STOKESLET_CAMPAIGN [LX_CAMPAIGN]
           [--md OUT.md]
The folders are `ibsweep run` outputs (summary.parquet and cases/<id>/timeseries.parquet) of
results/stokeslet/channel_ib.toml, channel_stokeslet.toml and channel_lx_stokeslet.toml.

- stokeslet dt → 0: Richardson on the two finest steps with the order observed over three
  (dt = 5e-4, 2.5e-4, 1.25e-4), first order if the observed one is not in [0.5, 3].
- IB h → 0 at fixed σ: Richardson on σ/h = 2 and 4 with the order observed over σ/h = 1, 2, 4,
  where all three were run (IB runs at dt = 5e-4); the IB time error from dt = 5e-4, 2.5e-4,
  1.25e-4 at σ/h = 1 and 5e-4, 2.5e-4 at σ/h = 2, and both limits together.
- Ly → ∞ (Lx = 2 fixed): a + b/Ly² through Ly = 2 and 4."""
import math
import os
import sys

import polars as pl

from run_tables import emit, take_md

DTS = (5e-4, 2.5e-4, 1.25e-4)


def summary(folder):
    d = pl.read_parquet(os.path.join(folder, "summary.parquet"))
    return d.filter(pl.col("status") == "done")


def theta(folder, case_id):
    t = pl.read_parquet(os.path.join(folder, "cases", case_id, "timeseries.parquet"))
    return dict(zip([round(x, 6) for x in t["t"].to_list()], t["theta_deg"].to_list()))


def max_dtheta(a, b):
    common = sorted(set(a) & set(b))
    return max(abs(a[t] - b[t]) for t in common) if common else float("nan")


def vff(kb):
    return f"{0.16 / kb:.0f}"


def richardson(b1, b2, b3):
    """Observed order over three halvings and the limit from the two finest."""
    d1, d2 = b1 - b2, b2 - b3
    p = math.log2(d1 / d2) if d1 * d2 > 0 else float("nan")
    q = p if 0.5 <= p <= 3 else 1.0
    return p, b3 + (b3 - b2) / (2 ** q - 1)


def stokeslet_table(sk):
    out = ["| VFF | Ly | min β, dt = 5e-4 | 2.5e-4 | 1.25e-4 | observed order | dt → 0 | class |",
           "|---|---|---|---|---|---|---|---|"]
    limit = {}
    for (kb, ly), g in sorted(sk.group_by(["Kb", "Ly"]), key=lambda kg: (kg[0][1], -kg[0][0])):
        b = {round(r["dt"], 8): r for r in g.iter_rows(named=True)}
        vals = [b[dt]["min_beta_deg"] for dt in DTS]
        p, lim = richardson(*vals)
        limit[(kb, ly)] = (lim, b[DTS[0]])
        out.append(f"| {vff(kb)} | {ly:g} | {vals[0]:.2f} | {vals[1]:.2f} | {vals[2]:.2f} | "
                   f"{p:.2f} | {lim:.2f} | {b[DTS[0]]['orbit_class']} |")
    return out, limit


def ib_table(ib, ib_dir, sk_dir, limit):
    out = ["| VFF | Ly | IB grid (σ/h) | IB min β | class | stokeslet dt → 0 | IB − stokeslet | "
           "class | max abs Δθ(t) |",
           "|---|---|---|---|---|---|---|---|---|"]
    for r in sorted(ib.iter_rows(named=True), key=lambda r: (r["Ly"], -r["Kb"], r["nx"])):
        lim, s = limit[(r["Kb"], r["Ly"])]
        dth = max_dtheta(theta(ib_dir, r["case_id"]), theta(sk_dir, s["case_id"]))
        ratio = r["kernel_sigma"] / (r["Lx"] / r["nx"])
        grid = f"{r['nx']}×{r['ny']} ({ratio:g})"
        if abs(r["dt"] - DTS[0]) > 1e-12:
            grid += f", dt = {r['dt']:g}"
        out.append(
            f"| {vff(r['Kb'])} | {r['Ly']:g} | {grid} | "
            f"{r['min_beta_deg']:.2f} | {r['orbit_class']} | {lim:.2f} | "
            f"{r['min_beta_deg'] - lim:+.2f} | {s['orbit_class']} | {dth:.2f}° |")
    return out


def ladder_table(ib, limit):
    """IB at σ/h = 1, 2, 4 against the stokeslet per VFF and Ly, and both Ly → ∞."""
    beta = {}
    for r in ib.filter((pl.col("dt") - DTS[0]).abs() < 1e-12).iter_rows(named=True):
        ratio = round(r["kernel_sigma"] / (r["Lx"] / r["nx"]))
        beta[(r["Kb"], r["Ly"], ratio)] = r["min_beta_deg"]
    kbs = sorted({k[0] for k in beta}, reverse=True)
    lys = sorted({k[1] for k in beta})
    fmt = lambda v: "–" if v is None else f"{v:.2f}"  # noqa: E731
    out = ["| VFF | Ly | IB σ/h = 1 | IB σ/h = 2 | IB σ/h = 4 | IB h → 0 (order) | "
           "stokeslet dt → 0 | IB σ/h = 1 − stokeslet | finest IB − stokeslet |",
           "|---|---|---|---|---|---|---|---|---|"]
    for kb in kbs:
        for ly in lys:
            b = [beta.get((kb, ly, q)) for q in (1, 2, 4)]
            lim = limit[(kb, ly)][0]
            if None in b:
                finest = next(v for v in reversed(b) if v is not None)
                q = (1, 2, 4)[max(i for i, v in enumerate(b) if v is not None)]
                tail = f"{finest - lim:+.2f} (σ/h = {q})"
                h0 = "–"
            else:
                p, ext = richardson(*b)
                h0 = f"{ext:.2f} ({p:.2f})"
                tail = f"{ext - lim:+.2f} (h → 0)"
            out.append(f"| {vff(kb)} | {ly:g} | " + " | ".join(fmt(v) for v in b)
                       + f" | {h0} | {lim:.2f} | {b[0] - lim:+.2f} | {tail} |")
    # the IB time error where it was measured
    steps = {}
    for r in ib.iter_rows(named=True):
        ratio = round(r["kernel_sigma"] / (r["Lx"] / r["nx"]))
        steps.setdefault((r["Kb"], r["Ly"], ratio), {})[round(r["dt"], 8)] = r["min_beta_deg"]
    pairs = [(k, v) for k, v in sorted(steps.items()) if len(v) > 1]
    if pairs:
        out += ["", "| VFF | Ly | σ/h | IB dt = 5e-4 | 2.5e-4 | 1.25e-4 | observed order |",
                "|---|---|---|---|---|---|---|"]
        order = {}
        for (kb, ly, q), v in sorted(pairs, key=lambda kv: (-kv[0][0], kv[0][1], kv[0][2])):
            b = [v.get(dt) for dt in DTS]
            p = richardson(*b)[0] if None not in b else None
            if p is not None:
                order[(kb, ly)] = p
            out.append(f"| {vff(kb)} | {ly:g} | {q} | " + " | ".join(fmt(x) for x in b)
                       + f" | {fmt(p)} |")
        # both limits: β0 = β(h → 0, dt = 5e-4) + the dt → 0 correction measured at σ/h = 2
        # (the dt change is the same at σ/h = 1 and 2), at the observed order (1 if none)
        both = []
        for kb in kbs:
            b = [beta.get((kb, 0.5, q)) for q in (1, 2, 4)]
            v = steps.get((kb, 0.5, 2), {})
            if None in b or len(v) < 2:
                continue
            p = order.get((kb, 0.5), 1.0)
            q = p if 0.5 <= p <= 3 else 1.0
            h0 = richardson(*b)[1]
            lim = h0 + (v[DTS[1]] - v[DTS[0]]) * 2 ** q / (2 ** q - 1)
            both.append(f"| {vff(kb)} | {h0:.2f} | {lim:.2f} | {limit[(kb, 0.5)][0]:.2f} | "
                        f"{lim - limit[(kb, 0.5)][0]:+.2f} |")
        if both:
            out += ["", "| VFF (Ly = 0.5) | IB h → 0 at dt = 5e-4 | IB h → 0, dt → 0 | "
                    "stokeslet dt → 0 | IB − stokeslet |", "|---|---|---|---|---|"] + both
    # Ly → ∞ with Lx fixed: a + b/Ly² through Ly = 2 and 4 (4 → ∞ is 1/3 of 2 → 4)
    ext = lambda a2, a4: None if a2 is None or a4 is None else a4 + (a4 - a2) / 3.0  # noqa
    out += ["", "| VFF | stokeslet, Ly → ∞ | IB σ/h = 1, Ly → ∞ | − stokeslet | "
            "IB σ/h = 2, Ly → ∞ | − stokeslet |", "|---|---|---|---|---|---|"]
    for kb in kbs:
        se = ext(limit[(kb, 2.0)][0], limit[(kb, 4.0)][0])
        i1 = ext(beta.get((kb, 2.0, 1)), beta.get((kb, 4.0, 1)))
        i2 = ext(beta.get((kb, 2.0, 2)), beta.get((kb, 4.0, 2)))
        d1 = "–" if i1 is None else f"{i1 - se:+.2f}"
        d2 = "–" if i2 is None else f"{i2 - se:+.2f}"
        out.append(f"| {vff(kb)} | {se:.2f} | {fmt(i1)} | {d1} | {fmt(i2)} | {d2} |")
    return out


def lx_table(lx_dir):
    d = summary(lx_dir)
    out = ["| VFF | Lx = 2 | 4 | 8 | 16 | free space | Lx = 16 − free |",
           "|---|---|---|---|---|---|---|"]
    for kb in sorted(set(d["Kb"]), reverse=True):
        g = d.filter(pl.col("Kb") == kb)
        free = g.filter(~pl.col("stokeslet_walls"))["min_beta_deg"][0]
        walls = g.filter(pl.col("stokeslet_walls")).sort("Lx")
        vals = dict(zip(walls["Lx"].to_list(), walls["min_beta_deg"].to_list()))
        cells = [f"{vals[lx]:.2f}" for lx in (2.0, 4.0, 8.0, 16.0)]
        out.append(f"| {vff(kb)} | " + " | ".join(cells) + f" | {free:.2f} | "
                   f"{vals[16.0] - free:+.2f} |")
    return out


def main(argv):
    md, argv = take_md(argv)
    if len(argv) < 2:
        sys.exit(__doc__)
    ib_dir, sk_dir = argv[0], argv[1]
    ib, sk = summary(ib_dir), summary(sk_dir)
    sk_rows, limit = stokeslet_table(sk)
    out = ["### stokeslet with walls, min β (degrees) against dt", ""] + sk_rows
    out += ["", "### IB `stokes` against the stokeslet's dt → 0, case by case", ""]
    out += ib_table(ib, ib_dir, sk_dir, limit)
    out += ["", "### The Ly ladder: IB at σ/h = 1, 2, 4 and Ly → ∞", ""] + ladder_table(ib, limit)
    if len(argv) > 2:
        out += ["", "### Ly = 4: periodic length Lx against free space (dt = 2.5e-4)", ""]
        out += lx_table(argv[2])
    emit("\n".join(out) + "\n", md)


if __name__ == "__main__":
    main(sys.argv[1:])
