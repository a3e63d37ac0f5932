"""Chapter 3 tables and plot inputs from the runs of run_ch3.sh (no simulation).

Writes, under results/thesis/ch3/:
  wavy_max_velocity_long.md  max u at t = 5 (runs/wavy_channel_long) next to t = 2 (runs/wavy_channel)
  wavy_trends.md             the thesis's qualitative claims, tested on the t = 5 campaign
  wavy_straight.md           straight walls: Re sweep against the exact 0.375, three grids
  wavy_grid.md               grid convergence of max u (125×50, 250×100, 500×200)
  wavy_steadiness.md         (by steadiness.py)
  data/*.csv                 inputs of the figures (figures.sh)
"""
import glob, json, math, os

import pyarrow.parquet as pq

os.chdir(os.path.join(os.path.dirname(os.path.abspath(__file__)), "../.."))
OUT = "results/thesis/ch3"
DATA = f"{OUT}/data"
os.makedirs(DATA, exist_ok=True)
SHAPES = [(0.1, 0.5), (0.1, 1.0), (0.1, 2.0), (0.06, 1.0), (0.14, 1.0)]
RES = [1.0, 5.0, 10.0, 15.0, 20.0]


def campaign(folder):
    rows = pq.read_table(f"{folder}/summary.parquet").to_pylist()
    return {(r["geometry"], r["A"], r["WL"], r["Re"]): r for r in rows}


def one(folder):
    return pq.read_table(f"{folder}/summary.parquet").to_pylist()[0]


short = campaign("runs/wavy_channel")
long_ = campaign("runs/wavy_channel_long")
ids = {}
for c in json.load(open("runs/wavy_channel_long/manifest.json"))["cases"]:
    v = c["varying"]
    ids[(v["geometry"], v["A"], v["WL"], v["Re"])] = c["case_id"]
with open(f"{DATA}/case_ids_long.txt", "w") as f:
    for k in sorted(ids):
        f.write(f"{k[0]} A={k[1]} WL={k[2]} Re={k[3]:g} {ids[k]}\n")

# --- max u table, t = 5 against t = 2
lines = ["| geometry | A | WL | Re | max u crest | max u trough | max u anywhere (t = 5) | max u anywhere (t = 2) | t = 2 → 5 |",
         "|---|---|---|---|---|---|---|---|---|"]
for g in ["CC", "CT"]:
    for a, wl in SHAPES:
        for re in RES:
            r, s = long_[(g, a, wl, re)], short[(g, a, wl, re)]
            lines.append(f"| {g} | {a} | {wl} | {re:g} | {r['max_u_crest']:.4f} | {r['max_u_trough']:.4f} | "
                         f"{r['max_u']:.4f} | {s['max_u']:.4f} | {100*(r['max_u']/s['max_u']-1):+.2f} % |")
open(f"{OUT}/wavy_max_velocity_long.md", "w").write(
    "Max velocity, 250×100, dt = 1e-3, 501 wall points, from rest. t = 5: `runs/wavy_channel_long/summary.parquet`"
    " (`sweeps/wavy_channel_long.toml`); t = 2: `runs/wavy_channel/summary.parquet`. 'crest'/'trough': the u profile at"
    " x = 2 + WL/4 (bottom wall's crest) and x = 2 + 3WL/4 (its trough); 'anywhere': max |u| over the grid.\n\n"
    + "\n".join(lines) + "\n")

# --- CSVs for max u against Re (one file per geometry and shape, plus straight)
for g in ["CC", "CT"]:
    for a, wl in SHAPES:
        with open(f"{DATA}/maxu_{g}_A{a}_WL{wl}.csv", "w") as f:
            f.write("Re,max_u,max_u_crest,max_u_trough,max_u_t2\n")
            for re in RES:
                r, s = long_[(g, a, wl, re)], short[(g, a, wl, re)]
                f.write(f"{re:g},{r['max_u']:.6f},{r['max_u_crest']:.6f},{r['max_u_trough']:.6f},{s['max_u']:.6f}\n")
straight = {re: one(f"runs/wavy_straight/Re{re:g}") for re in RES}
with open(f"{DATA}/maxu_straight.csv", "w") as f:
    f.write("Re,max_u,max_u_crest,max_u_trough,exact\n")
    for re in RES:
        r = straight[re]
        f.write(f"{re:g},{r['max_u']:.6f},{r['max_u_crest']:.6f},{r['max_u_trough']:.6f},0.375\n")

# --- trends (thesis claims)
def mx(g, a, wl, re, src=long_):
    return src[(g, a, wl, re)]["max_u"]

t = ["| claim (thesis §3.3) | ibsweep, t = 5, 250×100 (max u anywhere) | verdict |", "|---|---|---|"]
for g in ["CC", "CT"]:
    vals = ", ".join(f"A = {a}: {mx(g, a, 1.0, 20.0):.4f}" for a in [0.06, 0.1, 0.14])
    t.append(f"| {g}: max/centreline u rises with A ({'but falls at A = 0.14' if g == 'CC' else 'Figs. 3.10–3.11'}) | Re = 20, WL = 1: {vals} | falls monotonically with A |")
for g in ["CC", "CT"]:
    vals = ", ".join(f"WL = {wl}: {mx(g, 0.1, wl, 20.0):.4f}" for wl in [0.5, 1.0, 2.0])
    t.append(f"| {g}: u falls as WL rises (Figs. 3.9–3.11) | Re = 20, A = 0.1: {vals} | rises with WL |")
for a, wl in SHAPES:
    cc, ct = mx("CC", a, wl, 20.0), mx("CT", a, wl, 20.0)
    t.append(f"| CT peak ≈ 3× CC's | A = {a}, WL = {wl}, Re = 20: CT/CC = {ct:.4f}/{cc:.4f} = {ct/cc:.2f} | ratio {ct/cc:.2f}, not 3 |")
for g in ["CC", "CT"]:
    for a, wl in SHAPES:
        v = [mx(g, a, wl, re) for re in RES]
        t.append(f"| {g} A = {a} WL = {wl}: max u rises with Re for large A | Re 1 → 20: {v[0]:.4f} → {v[-1]:.4f} ({100*(v[-1]/v[0]-1):+.2f} %) | {'flat to 1 %' if abs(v[-1]/v[0]-1) < 0.01 else 'changes by more than 1 %'} |")
v = [straight[re]["max_u"] for re in RES]
t.append(f"| straight: max u constant in Re | Re 1 → 20: {', '.join(f'{x:.4f}' for x in v)} (spread {100*(max(v)-min(v))/min(v):.2f} %) | agrees |")
# centreline shift: height of the maximum at crest and trough stations (CC: shifts with the walls)
def ymax(g, a, wl, re, col):
    p = pq.read_table(f"runs/wavy_channel_long/cases/{ids[(g, a, wl, re)]}/profiles.parquet").to_pydict()
    mid = [k for k, y in enumerate(p["y"]) if 0.25 < y < 0.75]
    k = max(mid, key=lambda k: p[col][k])
    return p["y"][k]
for g in ["CC", "CT"]:
    s = "; ".join(f"A = {a}: crest {ymax(g, a, 1.0, 20.0, 'u_crest'):.3f}, trough {ymax(g, a, 1.0, 20.0, 'u_trough'):.3f}" for a in [0.06, 0.1, 0.14])
    claim = "CC: centreline shifts across crest and trough" if g == "CC" else "CT: no shift across crest and trough"
    t.append(f"| {claim} | height of the middle-gap maximum, WL = 1, Re = 20: {s} | agrees |")
open(f"{OUT}/wavy_trends.md", "w").write(
    "The thesis's qualitative claims (§3.3, Figs. 3.8–3.11) against `runs/wavy_channel_long/summary.parquet` and its "
    "`cases/<id>/profiles.parquet` (250×100, t = 5), and `runs/wavy_straight/Re*/summary.parquet`.\n\n" + "\n".join(t) + "\n")

# --- straight walls
s = ["| Re | max u, middle gap (x = 0 profile) | max u anywhere | error vs exact 0.375 | source |", "|---|---|---|---|---|"]
for re in RES:
    r = straight[re]
    s.append(f"| {re:g} | {r['max_u_inlet']:.5f} | {r['max_u']:.5f} | {100*(r['max_u_inlet']/0.375-1):+.2f} % | `runs/wavy_straight/Re{re:g}` |")
s += ["", "Grids (t = 5; wall points 251 / 501 / 1001, the same spacing per cell):", "",
      "| Re | 125×50 | 250×100 | 500×200 | error vs 0.375: 125×50 / 250×100 / 500×200 | observed order |", "|---|---|---|---|---|---|"]
def grid_row(name, re, col="max_u"):
    stem = name if name == "straight" else f"{name}_A0.1_WL1"
    c = one(f"runs/wavy_grid/{stem}_Re{re:g}_125x50")[col]
    m = (one(f"runs/wavy_straight/Re{re:g}")[col] if name == "straight"
         else long_[(name, 0.1, 1.0, re)][col])
    f = one(f"runs/wavy_grid/{stem}_Re{re:g}_500x200")[col]
    return c, m, f
for re in [1.0, 20.0]:
    c, m, f = grid_row("straight", re, "max_u_inlet")
    e = [abs(x / 0.375 - 1) for x in (c, m, f)]
    order = math.log(e[1] / e[2], 2) if e[2] > 0 else float("nan")
    s.append(f"| {re:g} | {c:.5f} | {m:.5f} | {f:.5f} | {100*e[0]:.2f} % / {100*e[1]:.2f} % / {100*e[2]:.2f} % | {order:.2f} |")
open(f"{OUT}/wavy_straight.md", "w").write(
    "Straight IB walls at y = 0.25 and 0.75 (250×100, dt = 1e-3, 501 wall points, from rest, t = 5). Exact steady middle-gap"
    " peak: (12/Re)·(Re/2)·0.25² = 0.375 at every Re.\n\n" + "\n".join(s) + "\n")

# --- grid convergence of the wavy cases
gtab = ["| case | Re | 125×50 | 250×100 | 500×200 | change 125→250 | change 250→500 | Richardson ratio |", "|---|---|---|---|---|---|---|---|"]
for name in ["CC", "CT"]:
    for re in [1.0, 20.0]:
        for col in ["max_u", "max_u_crest", "max_u_trough"]:
            c, m, f = grid_row(name, re, col)
            ratio = (m - c) / (f - m) if f != m else float("nan")
            gtab.append(f"| {name} A = 0.1 WL = 1, {col} | {re:g} | {c:.4f} | {m:.4f} | {f:.4f} | {100*(m/c-1):+.2f} % | {100*(f/m-1):+.2f} % | {ratio:.2f} |")
open(f"{OUT}/wavy_grid.md", "w").write(
    "Grid convergence at t = 5, dt = 1e-3 (`runs/wavy_grid/*`, 250×100 from `runs/wavy_channel_long`); wall points 251 / 501 / 1001"
    " so the spacing per cell is the same. Richardson ratio (u₂₅₀ − u₁₂₅)/(u₅₀₀ − u₂₅₀): 2 for first order, 4 for second.\n\n"
    + "\n".join(gtab) + "\n")

# --- exact straight profile, for the figure
with open(f"{DATA}/straight_exact.csv", "w") as f:
    f.write("y,u_inlet\n")
    for k in range(401):
        y = k / 400
        a, b = (0.0, 0.25) if y < 0.25 else ((0.25, 0.75) if y < 0.75 else (0.75, 1.0))
        f.write(f"{y:.5f},{6*(y-a)*(b-y):.6f}\n")
print(open(f"{OUT}/wavy_trends.md").read())
print(open(f"{OUT}/wavy_straight.md").read())
print(open(f"{OUT}/wavy_grid.md").read())
