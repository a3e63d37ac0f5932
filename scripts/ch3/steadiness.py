"""Steadiness of the wavy-channel max velocities: t = 2 (runs/wavy_channel) against
t = 10 and 20 (runs/wavy_steady). Writes results/thesis/ch3/wavy_steadiness.md and
ch3/data/steady_<case>.csv (t, max_u) for the series figure."""
import glob, math, os, sys
import pyarrow.parquet as pq

os.chdir(os.path.join(os.path.dirname(os.path.abspath(__file__)), "../.."))
camp = pq.read_table("runs/wavy_channel/summary.parquet").to_pylist()
def key(r):
    return (r["geometry"], round(r["A"], 3), round(r["WL"], 3), round(r["Re"], 3))
base = {key(r): r for r in camp}
rows = []
os.makedirs("results/thesis/ch3/data", exist_ok=True)
for d in sorted(glob.glob("runs/wavy_steady/*/summary.parquet")):
    r = pq.read_table(d).to_pylist()[0]
    name = d.split("/")[-2]
    ts = pq.read_table(d.replace("summary", "timeseries")).to_pydict()
    def at(t):
        i = min(range(len(ts["t"])), key=lambda k: abs(ts["t"][k] - t))
        return ts["max_u"][i]
    b = base.get(key(r)) if r["wall_points"] == 501 else None
    rows.append((name, r, b, at(2.0), at(5.0), ts))
    with open(f"results/thesis/ch3/data/steady_{name}.csv", "w") as f:
        f.write("t,max_u\n")
        for t, u in zip(ts["t"], ts["max_u"]):
            f.write(f"{t:.4f},{u:.8f}\n")
out = ["| case | t_end | max u at t = 2 (same run) | campaign max u (t = 2) | max u at t = 5 | max u at t_end | change t = 2 → t_end | max u crest: t = 2 → t_end | max u trough: t = 2 → t_end |",
       "|---|---|---|---|---|---|---|---|---|"]
for name, r, b, u2, u5, ts in rows:
    ue = r["max_u"]
    bc = f"{b['max_u']:.5f}" if b else "—"
    cr = f"{b['max_u_crest']:.5f} → {r['max_u_crest']:.5f}" if b else f"— → {r['max_u_crest']:.5f}"
    tr = f"{b['max_u_trough']:.5f} → {r['max_u_trough']:.5f}" if b else f"— → {r['max_u_trough']:.5f}"
    out.append(f"| {name} | {r['t_end']:g} | {u2:.5f} | {bc} | {u5:.5f} | {ue:.5f} | {100*(ue-u2)/u2:+.2f} % | {cr} | {tr} |")
open("results/thesis/ch3/wavy_steadiness.md", "w").write(
    "Steadiness of max u (250×100, dt = 1e-3, from rest). Source: `runs/wavy_steady/*/summary.parquet` and\n"
    "`timeseries.parquet` (max u over the whole grid every 0.05), campaign values from `runs/wavy_channel/summary.parquet`.\n\n"
    + "\n".join(out) + "\n")

# Wall points against their targets (VTK snapshots of the runs with --fields vtk).
def wall_report(vtp, amp=0.1, wl=1.0):
    txt = open(vtp).read()
    a = txt[txt.find("<Points>"):txt.find("</Points>")]
    a = a[a.find(">", a.find("<DataArray")) + 1:a.find("</DataArray>")]
    v = list(map(float, a.split()))
    pts = [(v[i], v[i + 1]) for i in range(0, len(v), 3)]
    n = len(pts) // 2
    dx = 4.0 / n
    worst = zig = 0.0
    means = []
    for w, y0 in enumerate([0.25, 0.75]):
        d = [pts[w * n + k][0] - k * dx for k in range(n)]
        means.append(sum(d) / n)
        for k in range(n):
            x, y = pts[w * n + k]
            ty = y0 + amp * math.sin(2 * math.pi * k * dx / wl)
            worst = max(worst, math.hypot(x - k * dx, y - ty))
            zig = max(zig, abs(d[k] - 0.5 * (d[k - 1] + d[(k + 1) % n])))
    return worst, zig, sum(means) / 2

wl = ["| run | t | max \\|X − X_e\\| | max zig-zag \\|δx_k − ½(δx_{k−1} + δx_{k+1})\\| | mean δx |", "|---|---|---|---|---|"]
for run in ["CC_A0.1_WL1_Re1_t30", "CC_A0.1_WL1_Re1_t10_wp251", "CC_A0.1_WL1_Re20_t10_wp251"]:
    for f in sorted(glob.glob(f"runs/wavy_steady/{run}/fields/bodies_t*.vtp"))[1:]:
        t = float(f.split("bodies_t")[1][:-4])
        wr = wall_report(f)
        wl.append(f"| {run} | {t:g} | {wr[0]:.2e} | {wr[1]:.2e} | {wr[2]:.3e} |")
extra = ("\n\nWall points against their targets, CC A = 0.1 WL = 1 (`runs/wavy_steady/<run>/fields/bodies_t*.vtp`;"
         " h = 0.016 in x, 0.01 in y). The mean streamwise offset is the force balance's (≈ 0.375·(12/Re)/S = 4.5e-4/Re for"
         " straight walls) and does not change; the point-to-point zig-zag grows.\n\n" + "\n".join(wl) + "\n")
with open("results/thesis/ch3/wavy_steadiness.md", "a") as f:
    f.write(extra)
print("\n".join(out))
print(extra)
