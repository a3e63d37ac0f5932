"""Wall zig-zag filter before/after (issue 20 item 2): max u at t = 2, 5, 10, 30, the drift
t = 5 → 30 and the wall-point zig-zag at t = 30, for the runs DIR/<geom>_Re<Re>_wp<N>_f<F>
made by the commands in results/VALIDATION.md (Steadiness). Usage: wall_filter.py DIR"""
import glob, math, os, sys
import pyarrow.parquet as pq

root = sys.argv[1] if len(sys.argv) > 1 else "runs/wall_filter"


def zigzag(vtp, geom):
    # max |δx_k − ½(δx_{k−1} + δx_{k+1})| over both walls, δ = X − X_e (A = 0.1, WL = 1).
    txt = open(vtp).read()
    a = txt[txt.find("<Points>"):txt.find("</Points>")]
    a = a[a.find(">", a.find("<DataArray")) + 1:a.find("</DataArray>")]
    v = list(map(float, a.split()))
    pts = [(v[i], v[i + 1]) for i in range(0, len(v), 3)]
    n = len(pts) // 2
    z = 0.0
    for w in range(2):
        d = [pts[w * n + k][0] - k * 4.0 / n for k in range(n)]
        z = max(z, max(abs(d[k] - 0.5 * (d[k - 1] + d[(k + 1) % n])) for k in range(n)))
    return z


print("| case | wall_filter | max u, t = 2 | t = 5 | t = 10 | t = 30 | t = 5 → 30 | largest \\|u − u(5)\\| / u(5), t = 5–30 | zig-zag at t = 30 |")
print("|---|---|---|---|---|---|---|---|---|")
for d in sorted(glob.glob(f"{root}/*_f*/timeseries.parquet")):
    name = d.split("/")[-2]
    geom, re, wp, f = name.split("_")
    ts = pq.read_table(d).to_pydict()

    def at(t):
        i = min(range(len(ts["t"])), key=lambda k: abs(ts["t"][k] - t))
        return ts["max_u"][i]

    u5, u30 = at(5.0), at(30.0)
    worst = max(abs(u - u5) for t, u in zip(ts["t"], ts["max_u"]) if t >= 5.0) / u5
    vtps = glob.glob(os.path.join(os.path.dirname(d), "fields", "bodies_t030*.vtp"))
    z = f"{zigzag(vtps[0], geom):.1e}" if vtps else "—"
    print(f"| {geom} {re.replace('Re', 'Re = ')}, {wp[2:]} points | {f[1:]} | {at(2.0):.5f} | {u5:.5f} | "
          f"{at(10.0):.5f} | {u30:.5f} | {100 * (u30 - u5) / u5:+.3f} % | {100 * worst:.3f} % | {z} |")
