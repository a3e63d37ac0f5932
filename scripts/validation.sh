#!/usr/bin/env bash
# Regenerates the figures and tables behind results/VALIDATION.md from campaign summaries
# that already exist. Plotting and table extraction only: it runs no simulation.
#
# Usage: scripts/validation.sh [path/to/ibsweep]
#   TF=runs/two_filaments_coarse  MB=runs/membrane_coarse  OUT=results/validation (overridable)
# Writes results/validation/{*.png,*.md,data/*.csv}.
#
# The "not yet run" items of VALIDATION.md are filled in by running their sweeps first
# (commands in VALIDATION.md); this script then needs only new blocks like the ones below.
set -euo pipefail
cd "$(dirname "$0")/.."
bin=${1:-target/release/ibsweep}
tf=${TF:-runs/two_filaments_coarse}
mb=${MB:-runs/membrane_coarse}
out=${OUT:-results/validation}
mkdir -p "$out/data"

for f in "$tf/summary.parquet" "$mb/summary.parquet"; do
  [[ -f $f ]] || { echo "missing $f (run its campaign first, see VALIDATION.md)" >&2; exit 1; }
done

# ---------------------------------------------------------------------------------------
# 1. Tables (Markdown) and per-length CSV subsets for the plots.
# ---------------------------------------------------------------------------------------
python3 - "$tf/summary.parquet" "$mb/summary.parquet" "$out" <<'PY'
import csv, math, sys
from collections import Counter, defaultdict
import pyarrow.parquet as pq

tf_path, mb_path, out = sys.argv[1:]
tf = pq.read_table(tf_path).to_pylist()
mb = pq.read_table(mb_path).to_pylist()
RANK = {"rigid": 0, "springy": 1, "C": 2, "S": 3, "complex": 4}
ORDER = ["rigid", "springy", "C", "S", "complex"]
Ls = sorted({r["L"] for r in tf})
Ks = sorted({r["K"] for r in tf})

def g(x, p=3):
    return "—" if x is None or (isinstance(x, float) and math.isnan(x)) else f"{x:.{p}g}"

def write(name, lines):
    with open(f"{out}/{name}", "w") as fh:
        fh.write("\n".join(lines) + "\n")

def settings(rows, keys):
    c = Counter(tuple(r[k] for k in keys) for r in rows)
    return "; ".join(", ".join(f"{k}={v}" for k, v in zip(keys, vals)) + f" ({n} cases)"
                     for vals, n in c.most_common())

# --- CSV subsets -------------------------------------------------------------------------
tf_cols = ["case_id", "L", "K", "Kb", "VFF", "f1_orbit_class", "f2_orbit_class",
           "f1_min_beta_deg", "f1_contraction", "f2_contraction", "f1_tumbling_half_turns",
           "f1_full_rotations", "f1_x_displacement", "final_separation",
           "f1_max_length_error_pct", "status"]
def dump(path, rows, cols):
    with open(path, "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(cols)
        for r in rows:
            w.writerow([r[c] for c in cols])
for L in Ls:
    dump(f"{out}/data/tf_L{L}.csv", [r for r in tf if r["L"] == L], tf_cols)
dump(f"{out}/data/tf_all.csv", tf, tf_cols)
for r in mb:
    r["log10_flow_rate_ratio"] = math.log10(r["flow_rate_ratio"])
mb_cols = ["case_id", "L", "Hy", "Kb", "flow_rate_ratio", "log10_flow_rate_ratio",
           "length_change_pct", "max_length_error_pct", "self_excited",
           "oscillation_rel_amplitude", "status"]
for L in sorted({r["L"] for r in mb}):
    dump(f"{out}/data/mb_L{L}.csv", [r for r in mb if r["L"] == L], mb_cols)

# --- case ids for the time-series figures --------------------------------------------------
def pick(rows, **kv):
    m = [r for r in rows if all(abs(r[k] - v) < 1e-12 for k, v in kv.items())]
    assert len(m) == 1, (kv, len(m))
    return m[0]["case_id"]
top = max(tf, key=lambda r: (r["f1_tumbling_half_turns"], r["f1_full_rotations"]))
with open(f"{out}/data/series_cases.txt", "w") as fh:
    fh.write(f"tf_max_tumbling {top['case_id']}\n")
    fh.write(f"tf_L0.3_K16_Kb0.01 {pick(tf, L=0.3, K=16.0, Kb=0.01)}\n")
    for L in (0.75, 1.0, 1.25):
        fh.write(f"mb_L{L}_Hy0.5_Kb0.1 {pick(mb, L=L, Hy=0.5, Kb=0.1)}\n")
    fh.write(f"mb_L1.25_Hy0.25_Kb0.1 {pick(mb, L=1.25, Hy=0.25, Kb=0.1)}\n")

# --- two filaments: settings --------------------------------------------------------------
st = Counter(r["status"] for r in tf)
lines = ["# Two filaments (ch. 7): campaign settings and resolution", "",
         f"Source: `{tf_path}` ({len(tf)} rows; status: " +
         ", ".join(f"{k} {v}" for k, v in st.items()) + ").", "",
         "Settings: " + settings(tf, ["nx", "ny", "N", "dt_used", "t_end", "kernel", "scheme", "Re", "Ks", "D", "angle", "result_version"]), "",
         "| L | h = Ly/ny | ds = L/(N−1) | ds/h | L/h | median max ε % | largest max ε % (case) |",
         "|---|---|---|---|---|---|---|"]
for L in Ls:
    rs = [r for r in tf if r["L"] == L]
    r0 = rs[0]
    h = r0["Ly"] / r0["ny"]; ds = L / (r0["N"] - 1)
    e = sorted(r["f1_max_length_error_pct"] for r in rs)
    worst = max(rs, key=lambda r: r["f1_max_length_error_pct"])
    lines.append(f"| {L} | {h:.4g} | {ds:.4g} | {ds/h:.2f} | {L/h:.1f} | {e[len(e)//2]:.1f} | "
                 f"{worst['f1_max_length_error_pct']:.1f} (K={worst['K']:g}, Kb={worst['Kb']:g}) |")
same_cls = sum(r["f1_orbit_class"] == r["f2_orbit_class"] for r in tf)
same_tum = sum(r["f1_tumbling_half_turns"] == r["f2_tumbling_half_turns"] for r in tf)
mirror = max(abs(r["f1_x_displacement"] + r["f2_x_displacement"]) for r in tf)
lines += ["", f"Filament 1 vs 2: same orbit class in {same_cls}/{len(tf)} cases, same tumbling count in "
          f"{same_tum}/{len(tf)}; max |Δx₁ + Δx₂| = {mirror:.2g} (the scene is symmetric under a half-turn about the channel centre)."]
unst = [r for r in tf if r["status"] != "done"]
for r in unst:
    lines.append(f"Not finished: L={r['L']}, K={r['K']:g}, Kb={r['Kb']:g}: {r['status']} ({r['failure']}), "
                 f"t reached {r['t_reached']:.3g}, dt used {r['dt_used']:g}.")
write("tf_settings.md", lines)

# --- two filaments: orbit classes vs VFF ---------------------------------------------------
lines = ["# Two filaments: orbit classes (filament 1) and fractional contraction vs VFF", "",
         f"Source: `{tf_path}`. VFF = K·L³/(Re·Kb), Re = 0.1. Contraction = 1 − min d_ee/L.", "",
         "| L | class | cases | VFF range | mean contraction (f1) | contraction range |",
         "|---|---|---|---|---|---|"]
for L in Ls:
    rs = [r for r in tf if r["L"] == L]
    for c in ORDER:
        cr = [r for r in rs if r["f1_orbit_class"] == c]
        if not cr:
            continue
        v = [r["VFF"] for r in cr]; k = [r["f1_contraction"] for r in cr]
        lines.append(f"| {L} | {c} | {len(cr)} | {g(min(v))} – {g(max(v))} | {sum(k)/len(k):.3f} | {min(k):.3f} – {max(k):.3f} |")
lines += ["", "Where classes start and stop along VFF (all K pooled):", "",
          "| L | highest VFF still rigid | lowest VFF not rigid | lowest VFF of C/S/complex | contraction > 0.6: classes |",
          "|---|---|---|---|---|"]
for L in Ls:
    rs = [r for r in tf if r["L"] == L]
    rig = [r["VFF"] for r in rs if r["f1_orbit_class"] == "rigid"]
    non = [r["VFF"] for r in rs if r["f1_orbit_class"] != "rigid"]
    bent = [r["VFF"] for r in rs if RANK[r["f1_orbit_class"]] >= 2]
    hi = Counter(r["f1_orbit_class"] for r in rs if r["f1_contraction"] > 0.6)
    lines.append(f"| {L} | {g(max(rig)) if rig else '—'} | {g(min(non)) if non else '—'} | "
                 f"{g(min(bent)) if bent else '—'} | {', '.join(f'{k} {v}' for k, v in hi.items()) or 'none'} |")
lines += ["", "Is the class sequence monotone in Kb? For each (L, K), Kb walked from 1 down to 2.5e-4; "
          "a 'reversal' is a step to a class earlier in rigid → springy → C → S → complex:", "",
          "| L | K | classes, Kb = 1 → 2.5e-4 | reversals |", "|---|---|---|---|"]
abbrev = {"rigid": "R", "springy": "Sp", "C": "C", "S": "S", "complex": "X"}
for L in Ls:
    for K in Ks:
        rs = sorted([r for r in tf if r["L"] == L and r["K"] == K], key=lambda r: -r["Kb"])
        seq = [r["f1_orbit_class"] for r in rs]
        rev = sum(RANK[b] < RANK[a] for a, b in zip(seq, seq[1:]))
        lines.append(f"| {L} | {K:g} | {' '.join(abbrev[s] for s in seq)} | {rev} |")
lines += ["", "R rigid, Sp springy, C, S, X complex."]
# thesis Fig. 7.3 (L = 0.3, K = 16) and Fig. 4.5 example cases that fall on the grid
lines += ["", "Thesis Fig. 7.3 cases (L = 0.3, K = 16; classes read from §7.3.1's text):", "",
          "| Kb | VFF | thesis f1 / f2 | ibsweep f1 / f2 | ibsweep min β ° | contraction |", "|---|---|---|---|---|---|"]
thesis73 = {1.0: "rigid / rigid", 0.5: "springy / springy", 0.05: "C / S", 0.01: "complex / complex"}
for kb, th in thesis73.items():
    r = [r for r in tf if r["L"] == 0.3 and r["K"] == 16.0 and abs(r["Kb"] - kb) < 1e-12][0]
    lines.append(f"| {kb:g} | {g(r['VFF'])} | {th} | {r['f1_orbit_class']} / {r['f2_orbit_class']} | "
                 f"{r['f1_min_beta_deg']:.1f} | {r['f1_contraction']:.3f} |")
write("tf_orbit_classes.md", lines)

# --- tumbling ------------------------------------------------------------------------------
thesis_max = {0.1: 22, 0.2: 18, 0.3: 14}
lines = ["# Two filaments: tumbling (filament 1)", "",
         f"Source: `{tf_path}`. half-turns = passages of the unwrapped end-to-end angle through the vertical "
         "(5° dead band); full rotations = |θ_end − θ_0|/360°.", "",
         "| L | K | max half-turns (at Kb) | max full rotations | cases with ≥ 1 half-turn | thesis max over all K, Kb (Figs. 7.13–7.15) |",
         "|---|---|---|---|---|---|"]
for L in Ls:
    for K in Ks:
        rs = [r for r in tf if r["L"] == L and r["K"] == K]
        m = max(r["f1_tumbling_half_turns"] for r in rs)
        at = sorted(r["Kb"] for r in rs if r["f1_tumbling_half_turns"] == m)
        fr = max(r["f1_full_rotations"] for r in rs)
        n = sum(r["f1_tumbling_half_turns"] > 0 for r in rs)
        at_s = ", ".join(f"{x:g}" for x in at) if len(at) <= 4 else f"{len(at)} values"
        lines.append(f"| {L} | {K:g} | {m} ({at_s}) | {fr:.2f} | {n}/16 | {thesis_max[L] if K == 32 else ''} |")
t_end = tf[0]["t_end"]
lines += ["", f"For scale: a fluid element in simple shear turns at K/2 rad per unit time, i.e. over t = {t_end:g} it turns "
          + ", ".join(f"{K*t_end/2/(2*math.pi):.1f} times ({K*t_end/2/math.pi:.1f} half-turns) at K = {K:g}" for K in Ks)
          + ". A rigid rod turns more slowly than that on average (Jeffery)."]
write("tf_tumbling.md", lines)

# --- stiff filaments: orientation against the thin-rod limit --------------------------------
import os
lines = ["# Two filaments, Kb = 1: orientation θ of filament 1 against an infinitely thin rigid rod", "",
         f"Source: `{tf_path}` and each case's `timeseries.parquet`. Thin rod (Jeffery with r → ∞): "
         "dθ/dt = −K sin²θ, so cot θ = cot θ₀ + K t from θ₀ = 5°; it aligns and never tumbles. "
         "Entries: ibsweep θ ° / thin-rod θ °.", "",
         "| L | K | t = 0.5 | t = 1 | t = 2 | t = 3 | half-turns |", "|---|---|---|---|---|---|---|"]
case_dir = os.path.join(os.path.dirname(tf_path), "cases")
for r in sorted([r for r in tf if r["Kb"] == 1.0], key=lambda r: (r["L"], r["K"])):
    ts = pq.read_table(os.path.join(case_dir, r["case_id"], "timeseries.parquet")).to_pydict()
    cells = []
    for tt in (0.5, 1.0, 2.0, 3.0):
        i = min(range(len(ts["t"])), key=lambda k: abs(ts["t"][k] - tt))
        thin = math.degrees(math.atan(1.0 / (1.0 / math.tan(math.radians(r["angle"])) + r["K"] * ts["t"][i])))
        cells.append(f"{ts['f1_theta_deg'][i]:.2f} / {thin:.2f}")
    lines.append(f"| {r['L']} | {r['K']:g} | " + " | ".join(cells) + f" | {r['f1_tumbling_half_turns']} |")
lines += ["", "Jeffery with the thesis's r_e = 60 (§4.3.2) from θ₀ = 5°: first passage through the vertical after "
          + ", ".join(f"t = {(math.pi/2 + math.atan(60*math.tan(math.radians(5))))*(60**2+1)/(K*60):.1f} at K = {K:g}" for K in (8.0, 16.0, 32.0))
          + " (tan θ = r⁻¹ tan ψ, dψ/dt = −K r/(r²+1))."]
write("tf_rigid_alignment.md", lines)

# --- x-displacement and final separation ---------------------------------------------------
thesis_peak = {(0.1, 10.0): "0.005–0.025", (0.1, 32.0): "0.01–0.075",
               (0.3, 10.0): "0.05–0.1", (0.3, 32.0): "0.075–1.0"}
lines = ["# Two filaments: x-displacement of filament 1 and final separation", "",
         f"Source: `{tf_path}`. Δx = final − initial centroid x; separation = distance between the centroids at t_end "
         "(initially D = 0.3).", "",
         "| L | K | Δx₁ range | Kb of largest |Δx₁| | thesis Kb range of the Δx peak (Figs. 7.16–7.19) | "
         "separation at Kb = 2.5e-4 → 1 | separation min – max | trend of separation with Kb (Spearman ρ) |",
         "|---|---|---|---|---|---|---|---|"]
def spearman(x, y):
    def rank(v):
        o = sorted(range(len(v)), key=lambda i: v[i]); r = [0] * len(v)
        for k, i in enumerate(o): r[i] = k
        return r
    rx, ry = rank(x), rank(y); n = len(x)
    mx, my = sum(rx) / n, sum(ry) / n
    num = sum((a - mx) * (b - my) for a, b in zip(rx, ry))
    den = math.sqrt(sum((a - mx) ** 2 for a in rx) * sum((b - my) ** 2 for b in ry))
    return num / den
for L in Ls:
    for K in Ks:
        rs = sorted([r for r in tf if r["L"] == L and r["K"] == K], key=lambda r: r["Kb"])
        dx = [r["f1_x_displacement"] for r in rs]
        big = max(rs, key=lambda r: abs(r["f1_x_displacement"]))
        sep = [r["final_separation"] for r in rs]
        rho = spearman([r["Kb"] for r in rs], sep)
        lines.append(f"| {L} | {K:g} | {min(dx):+.3f} … {max(dx):+.3f} | {big['Kb']:g} ({big['f1_x_displacement']:+.3f}) | "
                     f"{thesis_peak.get((L, K), '—')} | {sep[0]:.3f} → {sep[-1]:.3f} | {min(sep):.3f} – {max(sep):.3f} | {rho:+.2f} |")
write("tf_migration.md", lines)

# --- membrane -------------------------------------------------------------------------------
mst = Counter(r["status"] for r in mb)
lines = ["# Membrane (ch. 6): settings", "",
         f"Source: `{mb_path}` ({len(mb)} rows; status: " + ", ".join(f"{k} {v}" for k, v in mst.items()) + ").", "",
         "Settings: " + settings(mb, ["nx", "ny", "N", "dt_used", "t_end", "kernel", "scheme", "Re", "Ks", "x0", "start", "result_version"]), "",
         "| L | ds = L/(N−1) | h | ds/h | largest max ε % |", "|---|---|---|---|---|"]
for L in sorted({r["L"] for r in mb}):
    rs = [r for r in mb if r["L"] == L]; r0 = rs[0]
    h = r0["Ly"] / r0["ny"]; ds = L / (r0["N"] - 1)
    lines.append(f"| {L} | {ds:.4g} | {h:.4g} | {ds/h:.2f} | {max(r['max_length_error_pct'] for r in rs):.2f} |")
write("mb_settings.md", lines)

t61 = {  # thesis Table 6.1: (L, Hy, Kb) -> (final length, % change); '-' entries as 0 change
    (0.75, 0.25, 10.0): (0.75, None), (0.75, 0.25, 1.0): (0.7507, 0.0525), (0.75, 0.25, 0.1): (0.8426, 7.8025),
    (0.75, 0.75, 10.0): (0.75, None), (0.75, 0.75, 1.0): (0.7504, 0.0300), (0.75, 0.75, 0.1): (0.8381, 7.3837),
    (1.0, 0.25, 10.0): (1.0, None), (1.0, 0.25, 1.0): (1.0126, 1.2443), (1.0, 0.25, 0.1): (1.1560, 13.4948),
    (1.0, 0.75, 10.0): (1.0, None), (1.0, 0.75, 1.0): (1.0089, 0.8821), (1.0, 0.75, 0.1): (1.1324, 11.6920),
    (1.25, 0.25, 10.0): (1.2502, 0.0160), (1.25, 0.25, 1.0): (1.4266, 12.3791), (1.25, 0.25, 0.1): (1.4664, 14.7572),
    (1.25, 0.75, 10.0): (1.2502, 0.0160), (1.25, 0.75, 1.0): (1.4085, 11.2531), (1.25, 0.75, 0.1): (1.4564, 14.1719),
}
lines = ["# Membrane: thesis Table 6.1 (% change in length) beside ibsweep", "",
         f"Source: `{mb_path}` (column `length_change_pct` = 100·(arc length at t_end − L)/L).", "",
         "| L | Hy | Kb | thesis final length | thesis % change | ibsweep final length | ibsweep % change | ratio thesis/ibsweep |",
         "|---|---|---|---|---|---|---|---|"]
for (L, Hy, Kb), (fl, pc) in t61.items():
    r = [r for r in mb if r["L"] == L and r["Hy"] == Hy and r["Kb"] == Kb][0]
    ours = r["length_change_pct"]
    ratio = f"{pc/ours:.0f}×" if pc and ours > 0 else "—"
    lines.append(f"| {L} | {Hy} | {Kb:g} | {fl} | {pc if pc is not None else '–'} | {L*(1+ours/100):.5f} | {ours:.4f} | {ratio} |")
write("mb_table_6_1.md", lines)

lines = ["# Membrane: flow-rate ratio Q_bottom/Q_top (mean over the last quarter of the run)", "",
         f"Source: `{mb_path}`. Reference for a rigid straight membrane spanning the channel: two slots of widths "
         "Hy and 1 − Hy under one pressure gradient carry flux ∝ width³, so Q_b/Q_t = (Hy/(1−Hy))³ = 1/27 = 0.0370 at Hy = 0.25, 1 at 0.5, 27 at 0.75.", "",
         "| L | Hy | ratio at Kb = 10 | ratio at Kb = 0.1 | min – max over 9 Kb | slot estimate |", "|---|---|---|---|---|---|"]
for L in sorted({r["L"] for r in mb}):
    for Hy in sorted({r["Hy"] for r in mb}):
        rs = sorted([r for r in mb if r["L"] == L and r["Hy"] == Hy], key=lambda r: r["Kb"])
        q = [r["flow_rate_ratio"] for r in rs]
        lines.append(f"| {L} | {Hy} | {rs[-1]['flow_rate_ratio']:.4g} | {rs[0]['flow_rate_ratio']:.4g} | {min(q):.4g} – {max(q):.4g} | {(Hy/(1-Hy))**3:.4g} |")
recip = max(abs(a["flow_rate_ratio"] * b["flow_rate_ratio"] - 1) for a in mb for b in mb
            if a["Hy"] == 0.25 and b["Hy"] == 0.75 and a["L"] == b["L"] and a["Kb"] == b["Kb"])
sym = max(abs(r["flow_rate_ratio"] - 1) for r in mb if r["Hy"] == 0.5)
lines += ["", f"Mirror symmetry: max |ratio(Hy=0.25)·ratio(Hy=0.75) − 1| = {recip:.1e}; max |ratio(Hy=0.5) − 1| = {sym:.1e}."]
write("mb_flow_rate.md", lines)

lines = ["# Membrane: self-excited oscillation at Hy = 0.5", "",
         f"Source: `{mb_path}` (`self_excited`: over the last quarter of the run the mid-point height swings by ≥ 1 % of its mean, "
         "crosses its mean ≥ 4 times and does not decay; `oscillation_rel_amplitude` is the half peak-to-peak swing over |mean|).", "",
         "| L | Hy | Kb | thesis (§6.3.2, Fig. 6.11) | ibsweep self_excited | rel. amplitude | t_end |", "|---|---|---|---|---|---|---|"]
for L, th in ((0.75, "no: permanent deformed state"), (1.0, "yes"), (1.25, "yes")):
    r = [r for r in mb if r["L"] == L and r["Hy"] == 0.5 and r["Kb"] == 0.1][0]
    lines.append(f"| {L} | 0.5 | 0.1 | {th} | {r['self_excited']} | {r['oscillation_rel_amplitude']:.2g} | {r['t_end']:g} |")
n_osc = sum(bool(r["self_excited"]) for r in mb)
lines += ["", f"Cases flagged self-excited over all {len(mb)}: {n_osc}. Largest relative amplitude anywhere: "
          f"{max(r['oscillation_rel_amplitude'] for r in mb):.2g}."]
write("mb_self_excited.md", lines)
print("tables and CSV subsets written to", out)
PY

# ---------------------------------------------------------------------------------------
# 2. Figures.
# ---------------------------------------------------------------------------------------
echo "figures:"
# Resolution labels for the titles, read from the summaries (e.g. "256×64, t=3").
label() {
  python3 -c 'import sys, pyarrow.parquet as pq
r = pq.read_table(sys.argv[1], columns=["nx", "ny", "t_end"]).to_pylist()[0]
print("%d×%d, t=%g" % (r["nx"], r["ny"], r["t_end"]))' "$1"
}
tfres=$(label "$tf/summary.parquet")
mbres=$(label "$mb/summary.parquet")
"$bin" plot regime "$tf/summary.parquet" --x VFF --class f1_orbit_class --by L --logx \
  --title "Two filaments ($tfres): orbit class of filament 1 over VFF, by L" -o "$out/tf_orbit_class_by_L.png" >/dev/null
for L in 0.1 0.2 0.3; do
  d="$out/data/tf_L$L.csv"
  "$bin" plot regime "$d" --x VFF --class f1_orbit_class --by Kb --logx --logy \
    --title "L=$L: orbit class (f1) over VFF and Kb ($tfres)" -o "$out/tf_L${L}_orbit_class.png" >/dev/null
  "$bin" plot regime "$d" --x VFF --class f1_orbit_class --by f1_contraction --logx \
    --title "L=$L: fractional contraction (f1) over VFF ($tfres)" -o "$out/tf_L${L}_contraction.png" >/dev/null
  "$bin" plot surface "$d" --x Kb --y K --z f1_tumbling_half_turns --logx \
    --title "L=$L: tumbling half-turns (f1) ($tfres)" -o "$out/tf_L${L}_tumbling.png" >/dev/null
  "$bin" plot surface "$d" --x Kb --y K --z f1_x_displacement --logx \
    --title "L=$L: x-displacement of filament 1 ($tfres)" -o "$out/tf_L${L}_x_displacement.png" >/dev/null
  "$bin" plot surface "$d" --x Kb --y K --z final_separation --logx \
    --title "L=$L: final centroid separation ($tfres)" -o "$out/tf_L${L}_separation.png" >/dev/null
  "$bin" plot surface "$d" --x Kb --y K --z f1_max_length_error_pct --logx \
    --title "L=$L: max length error % (f1) ($tfres)" -o "$out/tf_L${L}_length_error.png" >/dev/null
done
for L in 0.75 1.0 1.25; do
  d="$out/data/mb_L$L.csv"
  "$bin" plot surface "$d" --x Kb --y Hy --z log10_flow_rate_ratio --logx \
    --title "Membrane L=$L: log10 Q_bottom/Q_top ($mbres)" -o "$out/mb_L${L}_flow_rate_ratio.png" >/dev/null
  "$bin" plot surface "$d" --x Kb --y Hy --z length_change_pct --logx \
    --title "Membrane L=$L: % change in length at t_end ($mbres)" -o "$out/mb_L${L}_length_change.png" >/dev/null
done
while read -r name id; do
  case $name in
    tf_*) dir="$tf/cases/$id"; y=theta; y2=d_ee ;;
    mb_*) dir="$mb/cases/$id"; y=membrane_y_mid; y2=length_error ;;
  esac
  "$bin" plot series "$dir" --y "$y" --y2 "$y2" -o "$out/series_$name.png" >/dev/null
done < "$out/data/series_cases.txt"
ls "$out"/*.png | sed 's/^/  /'
