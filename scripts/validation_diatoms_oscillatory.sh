#!/usr/bin/env bash
# Tables and figures for the diatom chains (thesis §4.3.3, Tables 4.5–4.6) and the clamped
# filament in oscillatory flow (thesis ch. 5, Tables 5.3 and 5.5, Fig. 5.12) in
# results/VALIDATION.md. Plotting and table extraction only: it runs no simulation.
#
# Usage: scripts/validation_diatoms_oscillatory.sh [path/to/ibsweep]
#   DI=runs/diatoms  DIF=runs/diatoms_fine  OS=runs/oscillatory  OSC=runs/oscillatory_checks
#   OUT=DIR (default: filed by chapter under results/thesis/ch4, ch5)
# The campaigns are made by
#   ibsweep run sweeps/diatoms.toml --out runs/diatoms
#   ibsweep run sweeps/diatoms_fine.toml --out runs/diatoms_fine
#   ibsweep run sweeps/oscillatory.toml --out runs/oscillatory
#   ibsweep run sweeps/oscillatory_checks.toml --out runs/oscillatory_checks
# Each part is skipped if its campaign folder has no summary.parquet.
set -euo pipefail
cd "$(dirname "$0")/.."
bin=${1:-target/release/ibsweep}
di=${DI-runs/diatoms}
dif=${DIF-runs/diatoms_fine}
os=${OS-runs/oscillatory}
osc=${OSC-runs/oscillatory_checks}
# Without OUT the files are written to a scratch folder, then filed by chapter.
if [[ -n ${OUT:-} ]]; then out=$OUT; place=; else out=$(mktemp -d); place=1; fi
mkdir -p "$out/data/osc_tips"
have() { [[ -f $1/summary.parquet ]]; }

# ---------------------------------------------------------------------------------------
# Diatom chains. The thesis calls a chain recuperative if it "undergoes initial deformation and
# with the progression of simulation time retains its original shape", and non-recuperative
# if its dynamics "is concentrated more towards the formation of S-shape deformations". Two
# readings are tabulated: A, the chain never folds (min β ≥ 90°, class rigid or springy) and
# ends within 5 % of straight; B (chosen after seeing rule A's result), it ends within 5 % of
# straight (d_ee(t_end) ≥ 0.95 L), whatever it did before.
# ---------------------------------------------------------------------------------------
if have "$di"; then
python3 - "$di" "$dif" "$out" <<'PY'
import csv, math, sys
import pyarrow.parquet as pq

di, dif, out = sys.argv[1:]
THESIS = {  # case: (L, K, Kb, VFF, class, t_sb, t_p, t_d, t_r) from Tables 4.5-4.6
    1: (0.25, 1, 1e-4, 89.4, "recuperative", 54.0, None, None, None),
    2: (0.25, 2, 1e-4, 178.8, "recuperative", 22.0, 26.0, 4.0, 22.5),
    3: (0.25, 1, 1e-5, 894.2, "non-recuperative", 24.0, 34.0, 10.0, 25.0),
    4: (0.25, 2, 1e-5, 1788, "non-recuperative", 7.5, 15.0, 7.5, 11.0),
    5: (0.3125, 1, 1e-4, 174.4, "recuperative", 58.0, None, None, None),
    6: (0.3125, 2, 1e-4, 348.9, "recuperative", 30.0, 34.0, 4.0, 22.0),
    7: (0.3125, 1, 1e-5, 1744, "non-recuperative", 27.5, 37.5, 10.0, 23.0),
    8: (0.3125, 2, 1e-5, 3489, "non-recuperative", 10.0, 17.5, 7.5, 7.4),
    "Re 0.875": (0.25, 0.5, 1e-4, 44.0, "recuperative (Fig. 4.27)", None, None, None, None),
    "Re 8.0": (0.5345, 1, 1e-4, 872.0, "non-recuperative: S between t = 30 and 45 (Fig. 4.28)", None, None, None, None),
}

def g(x, p=3):
    return "—" if x is None or (isinstance(x, float) and math.isnan(x)) else f"{x:.{p}g}"

def find(rows, L, K, Kb):
    m = [r for r in rows if abs(r["L"] - L) < 1e-9 and abs(r["K"] - K) < 1e-9 and abs(r["Kb"] - Kb) < 1e-15]
    return m[0] if m else None

def series(root, r):
    return pq.read_table(f"{root}/cases/{r['case_id']}/timeseries.parquet").to_pydict()

def recuperative(r, ts):
    end = ts["d_ee"][-1] / r["L"]
    return (r["min_beta_deg"] >= 90 and end >= 0.95), end

def recuperative_b(r, ts):
    return ts["d_ee"][-1] / r["L"] >= 0.95

def straight_after_fold(r, ts):
    # fraction of the run after the first fold (d_ee < 0.9 L) spent straight (d_ee ≥ 0.95 L)
    x = [d / r["L"] for d in ts["d_ee"]]
    i0 = next((i for i, v in enumerate(x) if v < 0.9), None)
    return None if i0 is None else sum(v >= 0.95 for v in x[i0:]) / len(x[i0:])

def min_last(r, ts, frac=0.1):
    t_end = ts["t"][-1]
    return min(d for t, d in zip(ts["t"], ts["d_ee"]) if t >= (1 - frac) * t_end) / r["L"]

rows = pq.read_table(f"{di}/summary.parquet").to_pylist()
r0 = rows[0]
lines = ["# Diatom chains in shear flow (thesis §4.3.3, Tables 4.5–4.6)", "",
         f"Source: `{di}/summary.parquet` and each case's `timeseries.parquet`. Settings: Lx = {r0['Lx']:g}, "
         f"{r0['nx']}×{r0['ny']} (h = 1/{r0['ny'] / r0['Ly']:g}), {r0['scheme']}, dt = {r0['dt']:g}, t = {r0['t_end']:g}, "
         f"Re = {r0['Re']:g}, Ks = {r0['Ks']:g}, {r0['angle']:g}° tilt, {r0['kernel']} kernel.", "",
         "Recuperative, reading A: min β ≥ 90° (class rigid or springy) and d_ee(t_end) ≥ 0.95 L. "
         "Reading B (chosen after seeing A's result): d_ee(t_end) ≥ 0.95 L. "
         "\"Straight after the first fold\": the fraction of the run after d_ee first falls below 0.9 L that has d_ee ≥ 0.95 L.", "",
         "| case | L | K | Kb | VFF thesis / ibsweep | thesis | ibsweep A (class, min β, contraction, d_ee(t_end)/L, half-turns) | B | min d_ee/L over the last 10 % | straight after the first fold | t_sb thesis / ibsweep | t_p | t_d | t_r | max ε % |",
         "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
agree = agree_b = 0
curves = []
for case, (L, K, Kb, vff, cls, tsb, tp, td, tr) in THESIS.items():
    r = find(rows, L, K, Kb)
    if r is None:
        lines.append(f"| {case} | {L} | {K} | {Kb:g} | {vff} | {cls} | not run | | | | | | | | |")
        continue
    ts = series(di, r)
    rec, end = recuperative(r, ts)
    mine = "recuperative" if rec else "non-recuperative"
    agree += mine == cls.split(" ")[0]
    mine_b = "recuperative" if recuperative_b(r, ts) else "non-recuperative"
    agree_b += mine_b == cls.split(" ")[0]
    curves.append((case, r, ts))
    lines.append(
        f"| {case} | {L} | {K} | {Kb:g} | {vff} / {r['VFF']:.1f} | {cls} | **{mine}** ({r['orbit_class']}, {r['min_beta_deg']:.1f}°, "
        f"{r['contraction']:.2f}, {end:.3f}, {r['tumbling_half_turns']}) | {mine_b} | {min_last(r, ts):.3f} | {g(straight_after_fold(r, ts), 2)} | {g(tsb)} / {g(r['t_sb'])} | {g(tp)} / {g(r['t_p'])} | "
        f"{g(td)} / {g(r['t_d'])} | {g(tr)} / {g(r['t_r'])} | {r['max_length_error_pct']:.2f} |")
lines += ["", f"Recuperative or not agrees with the thesis in {agree} (reading A) and {agree_b} (reading B) of {len(curves)} cases.", "",
          "t_p is the time of the minimum of d_ee over the whole run; for a chain that never buckles it is "
          "just the end of the run, and the thesis leaves it blank (—)."]

# Convergence: the fine-grid, small-dt and long-channel repeats of cases 1 and 4.
if dif and __import__("os").path.exists(f"{dif}/summary.parquet"):
    fine = pq.read_table(f"{dif}/summary.parquet").to_pylist()
    lines += ["", "## Convergence: cases 1 and 4 repeated", "",
              f"Source: `{dif}/summary.parquet` (`sweeps/diatoms_fine.toml`).", "",
              "| case | Lx | grid | N | dt | class, min β | contraction | half-turns | d_ee(t_end)/L | t_sb | t_p | t_d | t_r | recuperative A / B | wall s |",
              "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for case in (1, 4):
        L, K, Kb = THESIS[case][:3]
        base = find(rows, L, K, Kb)
        others = [r for r in fine if abs(r["K"] - K) < 1e-9 and abs(r["Kb"] - Kb) < 1e-15]
        for r, root in [(base, di)] + [(o, dif) for o in sorted(others, key=lambda o: (o["Lx"], o["nx"], -o["dt"]))]:
            if r is None:
                continue
            ts = series(root, r)
            rec, end = recuperative(r, ts)
            lines.append(f"| {case} | {r['Lx']:g} | {r['nx']}×{r['ny']} | {r['N']} | {r['dt']:g} | {r['orbit_class']}, {r['min_beta_deg']:.1f}° | "
                         f"{r['contraction']:.3f} | {r['tumbling_half_turns']} | {end:.3f} | {g(r['t_sb'])} | {g(r['t_p'])} | {g(r['t_d'])} | {g(r['t_r'])} | "
                         f"{rec} / {recuperative_b(r, ts)} | {r['wall_seconds']:.0f} |")
with open(f"{out}/diatoms.md", "w") as fh:
    fh.write("\n".join(lines) + "\n")

# d_ee/L and β against t for every case, one column per case, for `ibsweep plot series`.
n = min(len(ts["t"]) for _, _, ts in curves)
name = lambda c: f"case{c}" if isinstance(c, int) else c.replace(" ", "").replace(".", "p")
with open(f"{out}/data/diatoms_series.csv", "w", newline="") as fh:
    w = csv.writer(fh, lineterminator="\n")
    w.writerow(["t"] + [f"dee_{name(c)}" for c, _, _ in curves] + [f"beta_{name(c)}" for c, _, _ in curves])
    for i in range(n):
        w.writerow([f"{x:.6g}" for x in [curves[0][2]["t"][i]] + [ts["d_ee"][i] / r["L"] for _, r, ts in curves]
                    + [ts["beta_deg"][i] for _, _, ts in curves]])
print("diatoms.md written")
PY
cols() { head -1 "$out/data/diatoms_series.csv" | tr ',' '\n' | grep "^$1" | grep -E "$2" | paste -sd, ; }
"$bin" plot profile "$out/data/diatoms_series.csv" --x t --y "$(cols dee_ 'case[1256]$|Re0p875')" \
  --ylabel "d_ee / L" --title "Diatom chains the thesis calls recuperative (cases 1, 2, 5, 6, Re 0.875)" \
  -o "$out/diatoms_recuperative_thesis.png" >/dev/null
"$bin" plot profile "$out/data/diatoms_series.csv" --x t --y "$(cols dee_ 'case[3478]$|Re8')" \
  --ylabel "d_ee / L" --title "Diatom chains the thesis calls non-recuperative (cases 3, 4, 7, 8, Re 8.0)" \
  -o "$out/diatoms_nonrecuperative_thesis.png" >/dev/null
fi

# ---------------------------------------------------------------------------------------
# Clamped filament in oscillatory flow (ch. 5). Angles θ from the flow direction (θ = 90° is
# upright). The analysis window is t ∈ [2, 3] (SPEC: "analyse 2–3").
# ---------------------------------------------------------------------------------------
if have "$os"; then
python3 - "$os" "$out" <<'PY'
import csv, math, sys
from collections import defaultdict
import pyarrow.parquet as pq

os_, out = sys.argv[1:]
rows = pq.read_table(f"{os_}/summary.parquet").to_pylist()
rows = [r for r in rows if r["status"] == "done"]
flow = lambda r: "SOFPS" if abs(r["phase"]) > 1e-9 else "SOF"
T0, T1 = 2.0, 3.0

def window(r):
    ts = pq.read_table(f"{os_}/cases/{r['case_id']}/timeseries.parquet").to_pydict()
    idx = [i for i, t in enumerate(ts["t"]) if T0 - 1e-9 <= t <= T1 + 1e-9]
    return ts, idx

feat = {}
for r in rows:
    ts, idx = window(r)
    th = [ts["theta_deg"][i] for i in idx]
    dx = [ts["tip_x"][i] - r["x0"] for i in idx]
    dee = [ts["d_ee"][i] / r["L"] for i in idx]
    feat[r["case_id"]] = dict(
        mean_theta=sum(th) / len(th), min_theta=min(th), max_theta=max(th),
        dx_min=min(dx) / r["L"], dx_max=max(dx) / r["L"],
        dx_all_min=min(x - r["x0"] for x in ts["tip_x"]) / r["L"], dx_all_max=max(x - r["x0"] for x in ts["tip_x"]) / r["L"],
        dee_min=min(dee), dee_all_min=min(ts["d_ee"]) / r["L"], dev_max=100 * max(abs(1 - x) for x in dee), dev_mean=100 * sum(abs(1 - x) for x in dee) / len(dee),
        dev_all_max=100 * max(abs(ts["d_ee"][i] / r["L"] - 1) for i in range(len(ts["t"]))),
        max_u=max(ts["max_u"]), ts=ts)

def pattern(f):
    # ibsweep's reading of the thesis's three words (Table 5.3, Figs. 5.7-5.9: a "retarded
    # extension and smaller sweep span" against "a full sweeping pattern with good
    # extensions in x"), with round thresholds chosen once and not tuned to the thesis: the tip sweeps
    # if its x-range over the run is at least L/2; the sweep has "appreciable bending" if the
    # end-to-end distance also falls below 0.95 L; otherwise the motion is "retarded". Whether
    # a sweep is symmetric about the base is not tested: at period 4 a t = 3 run sweeps once.
    span = f["dx_all_max"] - f["dx_all_min"]
    if span < 0.5:
        return "retarded"
    return "sweep with appreciable bending" if f["dee_all_min"] < 0.95 else "sweep"

THESIS_53 = {(0.4, 1e-3, "SOF"): ("Retarded", 0.474), (0.4, 1e-4, "SOF"): ("Symmetrical sweep", 0.216),
             (0.6, 1e-3, "SOF"): ("Retarded", 0.352), (0.6, 1e-4, "SOF"): ("Symmetrical sweep", 0.092),
             (0.8, 1e-3, "SOF"): ("Symmetrical sweep", 0.248), (0.8, 1e-4, "SOF"): ("sweep with appreciable bending", 0.03),
             (0.8, 1e-3, "SOFPS"): ("Symmetrical sweep", 0.348), (0.8, 1e-4, "SOFPS"): ("sweep with appreciable bending", 0.038)}
groups = defaultdict(list)
for r in rows:
    if r["Re"] >= 50:
        groups[(r["L"], r["Kb"], flow(r))].append(r)
r0 = rows[0]
lines = ["# Filament clamped on the wall in oscillatory flow (thesis ch. 5)", "",
         f"Source: `{os_}/summary.parquet` and each case's `timeseries.parquet`. Settings: {r0['Lx']:g}×{r0['Ly']:g}, "
         f"{r0['nx']}×{r0['ny']}, N = {r0['N']}, {r0['scheme']}, dt = {r0['dt']:g}, t = {r0['t_end']:g}, start from {r0['start']}, "
         f"St = {r0['St']:g}, Ks = {r0['Ks']:g}, g(t) = (12/Re)·sin(π·St·t + φ) (period {2 / r0['St']:g}).", "",
         "θ is the end-to-end angle from the flow direction (90° = upright); window t ∈ [2, 3]. "
         "Tip excursion is (tip_x − x0)/L over the whole run; pattern rule: x-range of the tip ≥ L/2 is a sweep, "
         "and a sweep whose min d_ee < 0.95 L has appreciable bending; otherwise retarded.", "",
         "## Table 5.3: deformation pattern and slope of the mean angle against Re", "",
         "| L | Kb | flow | thesis pattern | ibsweep pattern (Re = 50 / 75 / 100) | mean θ over [2, 3], Re = 50 / 75 / 100 (°) | tip excursion at Re = 100 (min / max) | min d_ee/L at Re = 100 | thesis slope | ibsweep slope (°/unit Re) |",
         "|---|---|---|---|---|---|---|---|---|---|"]
for key in sorted(groups, key=lambda k: (k[2], k[0], -k[1])):
    rs = sorted(groups[key], key=lambda r: r["Re"])
    fs = [feat[r["case_id"]] for r in rs]
    res = [r["Re"] for r in rs]; th = [f["mean_theta"] for f in fs]
    if len(rs) >= 2:
        mr, mt = sum(res) / len(res), sum(th) / len(th)
        slope = sum((a - mr) * (b - mt) for a, b in zip(res, th)) / sum((a - mr) ** 2 for a in res)
        slope = f"{slope:+.3f}"
    else:
        slope = "—"
    tp, tsl = THESIS_53.get(key, ("—", "—"))
    last = fs[-1]
    lines.append(f"| {key[0]} | {key[1]:g} | {key[2]} | {tp} | {' / '.join(pattern(f) for f in fs)} | "
                 f"{' / '.join(f'{x:.1f}' for x in th)} | {last['dx_all_min']:+.2f} / {last['dx_all_max']:+.2f} | {last['dee_all_min']:.3f} | {tsl} | {slope} |")

THESIS_55 = {(1.0, "SOFPS"): 2.5, (1.0, "SOF"): 3.12, (0.1, "SOFPS"): 10.6, (0.1, "SOF"): 30.0, (0.01, "SOFPS"): 8.75, (0.01, "SOF"): 33.75}
lines += ["", "## Table 5.5: % deviation of d_ee from L (L = 0.8, Re = 10)", "",
          "| Kb | flow | thesis % | ibsweep max % over [2, 3] | mean % over [2, 3] | max % over the run | pattern | max u in the channel |",
          "|---|---|---|---|---|---|---|---|"]
for r in sorted((r for r in rows if r["Re"] == 10), key=lambda r: (-r["Kb"], flow(r))):
    f = feat[r["case_id"]]
    lines.append(f"| {r['Kb']:g} | {flow(r)} | {THESIS_55.get((r['Kb'], flow(r)), '—')} | {f['dev_max']:.2f} | {f['dev_mean']:.2f} | "
                 f"{f['dev_all_max']:.2f} | {pattern(f)} | {f['max_u']:.3f} |")
lines += ["", "## Largest fluid speed per Re (thesis §5.3.2: maximum velocity 1.38)", "",
          "| Re | max u over the run (all cases at this Re) |", "|---|---|"]
for re in sorted({r["Re"] for r in rows}):
    lines.append(f"| {re:g} | {max(feat[r['case_id']]['max_u'] for r in rows if r['Re'] == re):.3f} |")
with open(f"{out}/oscillatory.md", "w") as fh:
    fh.write("\n".join(lines) + "\n")

# Tip trajectories at Re = 100 (Fig. 5.12): one CSV per case with t, tip_x − x0, tip_y.
with open(f"{out}/data/osc_tips/cases.txt", "w") as fh:
    for r in sorted(rows, key=lambda r: (flow(r), r["Re"], r["L"], -r["Kb"])):
        ts = feat[r["case_id"]]["ts"]
        name = f"{flow(r)}_Re{r['Re']:g}_L{r['L']:g}_Kb{r['Kb']:g}"
        with open(f"{out}/data/osc_tips/tip_{name}.csv", "w", newline="") as c:
            w = csv.writer(c, lineterminator="\n")
            w.writerow(["t", "tip_dx", "tip_y", "theta_deg", "d_ee_over_L"])
            for i in range(len(ts["t"])):
                w.writerow([f"{x:.6g}" for x in (ts["t"][i], ts["tip_x"][i] - r["x0"], ts["tip_y"][i], ts["theta_deg"][i], ts["d_ee"][i] / r["L"])])
        fh.write(f"{name} {r['case_id']}\n")
print("oscillatory.md written")
PY
fi
if have "$os"; then
# Fig. 5.12: tip trajectories at Re = 100, per Kb, L = 0.4 / 0.6 / 0.8 (SOF).
for kb in 0.001 0.0001; do
  files=(); labels=()
  for L in 0.4 0.6 0.8; do
    files+=("$out/data/osc_tips/tip_SOF_Re100_L${L}_Kb${kb}.csv"); labels+=(--label "L = $L")
  done
  "$bin" plot profile "${files[@]}" --x tip_dx --y tip_y "${labels[@]}" --xlabel "tip x − x0" --ylabel "tip y" \
    --title "Tip trajectories, SOF, Re = 100, Kb = $kb, t ≤ 3 (cf. Fig. 5.12)" -o "$out/oscillatory_tips_Kb$kb.png" >/dev/null
done
fi

# Checks of the oscillatory campaign: time step, grid and the period-1 reading (St = 2).
if have "$os" && [[ -n $osc ]] && have "$osc"; then
python3 - "$os" "$osc" "$out" <<'PY'
import csv, sys
import pyarrow.parquet as pq

os_, osc, out = sys.argv[1:]
base = pq.read_table(f"{os_}/summary.parquet").to_pylist()
checks = pq.read_table(f"{osc}/summary.parquet").to_pylist()
flow = lambda r: "SOFPS" if abs(r["phase"]) > 1e-9 else "SOF"

def feats(root, r, t0, t1):
    ts = pq.read_table(f"{root}/cases/{r['case_id']}/timeseries.parquet").to_pydict()
    idx = [i for i, t in enumerate(ts["t"]) if t0 - 1e-9 <= t <= t1 + 1e-9]
    th = [ts["theta_deg"][i] for i in idx]
    dx = [(x - r["x0"]) / r["L"] for x in ts["tip_x"]]
    dev = max(abs(ts["d_ee"][i] / r["L"] - 1) for i in idx)
    return ts, sum(th) / len(th), min(dx), max(dx), 100 * dev, min(ts["d_ee"]) / r["L"]

def same(a, b, keys):
    return all(abs(a[k] - b[k]) < 1e-12 for k in keys)

lines = ["# Checks of the oscillatory campaign", "",
         f"Sources: `{osc}/summary.parquet` against the matching case of `{os_}/summary.parquet` "
         "(512×128, N = 100, implicit, dt = 1e-3, St = 0.5). Window t ∈ [2, 3].", "",
         "| case | change | mean θ (°) base / check | tip x-range / L base / check | max % d_ee deviation base / check | min d_ee / L base / check | wall s check |",
         "|---|---|---|---|---|---|---|"]
for c in sorted(checks, key=lambda r: (r["St"], -r["dt"], r["nx"])):
    if c["St"] != 0.5:
        continue
    b = next(r for r in base if same(r, c, ["L", "Kb", "Re", "phase"]))
    change = f"dt {b['dt']:g} → {c['dt']:g}" if c["dt"] != b["dt"] else f"{b['nx']}×{b['ny']}, N = {b['N']} → {c['nx']}×{c['ny']}, N = {c['N']}"
    fb, fc = feats(os_, b, 2, 3), feats(osc, c, 2, 3)
    lines.append(f"| L = {c['L']:g}, Kb = {c['Kb']:g}, Re = {c['Re']:g}, {flow(c)} | {change} | {fb[1]:.2f} / {fc[1]:.2f} | "
                 f"{fb[3] - fb[2]:.3f} / {fc[3] - fc[2]:.3f} | {fb[4]:.2f} / {fc[4]:.2f} | {fb[5]:.3f} / {fc[5]:.3f} | {c['wall_seconds']:.0f} |")
lines += ["", "## Period 1 (St = 2): the flow the thesis's text describes", "",
          "g = (12/Re)·sin(2πt): zero velocity forcing at t = 0, 0.5, 1, as §5.3.2 says of SOF. Window t ∈ [2, 3] = the third period.", "",
          "| case | mean θ (°) St = 0.5 / St = 2 | tip x-range / L over the run | tip x over [2, 3]: min / max (·L) | min d_ee / L | max u |",
          "|---|---|---|---|---|---|"]
for c in sorted((r for r in checks if r["St"] == 2.0), key=lambda r: r["L"]):
    b = next(r for r in base if same(r, c, ["L", "Kb", "Re", "phase"]))
    fb, fc = feats(os_, b, 2, 3), feats(osc, c, 2, 3)
    ts = fc[0]
    w = [(x - c["x0"]) / c["L"] for t, x in zip(ts["t"], ts["tip_x"]) if t >= 2 - 1e-9]
    lines.append(f"| L = {c['L']:g}, Kb = {c['Kb']:g}, Re = {c['Re']:g}, {flow(c)} | {fb[1]:.1f} / {fc[1]:.1f} | {fc[3] - fc[2]:.3f} | "
                 f"{min(w):+.3f} / {max(w):+.3f} | {fc[5]:.3f} | {max(ts['max_u']):.3f} |")
    with open(f"{out}/data/osc_tips/tip_St2_L{c['L']:g}.csv", "w", newline="") as fh:
        wr = csv.writer(fh, lineterminator="\n")
        wr.writerow(["t", "tip_dx", "tip_y"])
        for i in range(len(ts["t"])):
            wr.writerow([f"{x:.6g}" for x in (ts["t"][i], ts["tip_x"][i] - c["x0"], ts["tip_y"][i])])
with open(f"{out}/oscillatory_checks.md", "w") as fh:
    fh.write("\n".join(lines) + "\n")
print("oscillatory_checks.md written")
PY
if ls "$out"/data/osc_tips/tip_St2_L*.csv >/dev/null 2>&1; then
  "$bin" plot profile "$out"/data/osc_tips/tip_St2_L0.4.csv "$out"/data/osc_tips/tip_St2_L0.8.csv --x tip_dx --y tip_y \
    --label "L = 0.4" --label "L = 0.8" --xlabel "tip x − x0" --ylabel "tip y" \
    --title "Tip trajectories, SOF at St = 2 (period 1), Re = 50, Kb = 1e-4, t ≤ 3" -o "$out/oscillatory_tips_St2.png" >/dev/null
fi
fi
if [[ -n $place ]]; then python3 scripts/thesis_place.py "$out" results/thesis; fi
