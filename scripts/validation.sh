#!/usr/bin/env bash
# Regenerates the figures and tables behind results/VALIDATION.md from campaign summaries
# that already exist. Plotting and table extraction only: it runs no simulation.
#
# Usage: scripts/validation.sh [path/to/ibsweep]
#   TF=runs/two_filaments  MB=runs/membrane  OUT=DIR (default: filed by chapter under
#   results/thesis/ch4, ch6, ch7 by scripts/thesis_place.py)
#   Single-resolution extras (section 3), each skipped if its folder is missing or set empty:
#   JF=runs/jeffery  OC=runs/orbit_classes_256  OCC=runs/orbit_classes_cosine  MO=runs/membrane_osc
#   (OC: the orbit map at the scene defaults, sweeps/orbit_classes_256.toml)
# Writes $OUT/{*.png,*.svg,*.md,data/*.csv}.
#
# The two report folders are made by
#   scripts/validation.sh                          # 256×64 defaults + extras → results/thesis/chN
#   TF=runs/two_filaments_coarse MB=runs/membrane_coarse OUT=results/thesis/coarse_128x32 \
#     JF= OC= OCC= MO= scripts/validation.sh       # coarse 128×32
#
# The "not yet run" items of VALIDATION.md are filled in by running their sweeps first
# (commands in VALIDATION.md); this script then needs only new blocks like the ones below.
set -euo pipefail
cd "$(dirname "$0")/.."
bin=${1:-target/release/ibsweep}
tf=${TF:-runs/two_filaments}
mb=${MB:-runs/membrane}
# Without OUT the files are written to a scratch folder, then filed by chapter.
if [[ -n ${OUT:-} ]]; then out=$OUT; place=; else out=$(mktemp -d); place=1; fi
jf=${JF-runs/jeffery}
oc=${OC-runs/orbit_classes_256}
occ=${OCC-runs/orbit_classes_cosine}
mo=${MO-runs/membrane_osc}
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
lines += ["", "Total half-turns over the 48 cases of each L: " + ", ".join(
    f"L = {L}: {sum(r['f1_tumbling_half_turns'] for r in tf if r['L'] == L)} "
    f"({sum(r['f1_tumbling_half_turns'] > 0 for r in tf if r['L'] == L)} cases tumbling)" for L in Ls) + "."]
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

# ---------------------------------------------------------------------------------------
# 3. Single-resolution extras: Jeffery φ(α) (Fig. 4.8), the 42-case orbit-class map with
#    both kernels (Fig. 4.10) and the membrane bump experiment (§6.3.2). Each block runs only
#    if its campaign folder exists.
# ---------------------------------------------------------------------------------------
have() { [[ -n $1 && -f $1/summary.parquet ]]; }
if have "$jf"; then
python3 - "$jf" "$out" <<'PY'
# Jeffery time-at-angle. Angles: θ from the flow direction (ibsweep's theta_deg), α = 90° − θ
# from the vertical (the thesis's axis, its eq. 4.24). Jeffery (1922) for an ellipse of aspect
# ratio r in simple shear u = K·y (2-D, same in-plane law as a spheroid):
#     dθ/dt = −K (r² sin²θ + cos²θ)/(r² + 1)
# whose solution is tan θ = r⁻¹ tan ψ, ψ = ψ₀ − ω t, ω = K r/(r² + 1), tan ψ₀ = r tan θ₀.
# Time spent per unit angle ∝ 1/|dθ/dt|, so over whole orbits (period 2π(r + 1/r)/K)
#     φ(θ) = r / (π (r² sin²θ + cos²θ))   per radian, θ ∈ [0, π), i.e.
#     φ(α) = r / (π (r² cos²α + sin²α)),  bin fraction [atan2(sin α, r cos α)/π] between edges.
# Over a finite window [0, t_end] the distribution is 1/(t_end |dθ/dt|) restricted to the
# angles actually swept; that is what a t = 3 simulation (and the thesis's Fig. 4.8) measures.
import math, os, sys
import pyarrow.parquet as pq
jf, out = sys.argv[1:]
rows = sorted(pq.read_table(f"{jf}/summary.parquet").to_pylist(), key=lambda r: r["K"])

def jeff_theta(t, th0, K, r):
    """θ(t) in degrees (unwrapped) from θ₀; r = None is the infinitely thin rod."""
    if r is None:
        return math.degrees(math.atan2(1.0, 1.0 / math.tan(math.radians(th0)) + K * t))
    psi0 = math.atan(r * math.tan(math.radians(th0)))
    psi = psi0 - K * r / (r * r + 1) * t
    # continuous branch of atan(tan ψ / r)
    return math.degrees(math.atan(math.tan(psi) / r) + math.pi * math.floor((psi + math.pi / 2) / math.pi))
def thesis_alpha(t, K, r):
    """Thesis eq. 4.24, α = atan(r tan(K r t/(r²+1))) on its continuous branch (starts vertical)."""
    psi = K * r * t / (r * r + 1)
    return math.degrees(math.atan(r * math.tan(psi)) + math.pi * math.floor((psi + math.pi / 2) / math.pi))
def hist(alphas, lo, hi, w):
    n = round((hi - lo) / w); c = [0] * n
    for a in alphas:
        a = a % 180.0
        k = int((a - lo) // w)
        if 0 <= k < n: c[k] += 1
    tot = len(alphas)
    return [x / tot for x in c]
def full_orbit_bins(r, lo, hi, w):
    F = lambda a: math.atan2(math.sin(math.radians(a)), r * math.cos(math.radians(a))) / math.pi
    n = round((hi - lo) / w)
    return [F(lo + (k + 1) * w) - F(lo + k * w) for k in range(n)]
def interp(ts, ys, t):
    import bisect
    i = min(max(bisect.bisect_right(ts, t) - 1, 0), len(ts) - 2)
    f = (t - ts[i]) / (ts[i + 1] - ts[i])
    return ys[i] + f * (ys[i + 1] - ys[i])

DT = 1e-4  # time grid for all histograms (simulation interpolated linearly)
res = {}
for r0 in rows:
    K = r0["K"]; cid = r0["case_id"]; T = r0["t_end"]; th0 = r0["angle"]
    ts = pq.read_table(f"{jf}/cases/{cid}/timeseries.parquet").to_pydict()
    tg = [k * DT for k in range(int(round(T / DT)) + 1)]
    a_sim = [90.0 - interp(ts["t"], ts["theta_deg"], t) for t in tg]
    models = {"thin rod (r = ∞)": None, "r = 60": 60.0, "r = 10": 10.0}
    a_mod = {k: [90.0 - jeff_theta(t, th0, K, r) for t in tg] for k, r in models.items()}
    a_th = [thesis_alpha(t, K, 60.0) for t in tg]
    # best-fit r over θ(t) at the samples (grid in log r; r = 1e4 stands for "no finite r")
    best = min((sum((a - jeff_theta(t, th0, K, 10 ** (i / 100))) ** 2 for t, a in zip(ts["t"], ts["theta_deg"])), 10 ** (i / 100))
               for i in range(0, 401))
    th_end = ts["theta_deg"][-1]
    keff = (1 / math.tan(math.radians(th_end)) - 1 / math.tan(math.radians(th0))) / ts["t"][-1]
    t_l = ts["t"][-1] - 0.5; th_l = interp(ts["t"], ts["theta_deg"], t_l)
    keff_late = (1 / math.tan(math.radians(th_end)) - 1 / math.tan(math.radians(th_l))) / 0.5
    ad = pq.read_table(f"{jf}/cases/{cid}/angle_distribution.parquet").to_pylist()
    rms_thin = math.sqrt(sum((a - jeff_theta(t, th0, K, None)) ** 2 for t, a in zip(ts["t"], ts["theta_deg"])) / len(ts["t"]))
    res[K] = dict(row=r0, a_sim=a_sim, a_mod=a_mod, a_th=a_th, rms_best=math.sqrt(best[0] / len(ts["t"])), r_best=best[1],
                  rms_thin=rms_thin, th_end=th_end, keff=keff, keff_late=keff_late, ad=ad)

# --- table -------------------------------------------------------------------------------
r0 = rows[0]
lines = ["# Jeffery orbits (thesis Fig. 4.8): time-at-angle φ(α) of a stiff filament", "",
         f"Source: `{jf}/summary.parquet`, each case's `timeseries.parquet` and `angle_distribution.parquet`. "
         f"Settings: L = {r0['L']}, Kb = {r0['Kb']:g}, {r0['nx']}×{r0['ny']} (Ly = {r0['Ly']:g}, h = {r0['Ly']/r0['ny']:.4g}), N = {r0['N']}, "
         f"{r0['scheme']}, dt = {r0['dt_used']:g}, {r0['kernel']} kernel, t = {r0['t_end']:g}, from θ₀ = {r0['angle']:g}° (α₀ = {90-r0['angle']:g}°).", "",
         "Angles: θ from the flow direction, α = 90° − θ from the vertical (the thesis's axis). Jeffery for an ellipse of "
         "aspect ratio r: dθ/dt = −K(r² sin²θ + cos²θ)/(r² + 1), so the time spent per unit angle over whole orbits is "
         "**φ(α) = r / (π (r² cos²α + sin²α))** per radian (peak r/π at α = 90°, aligned with the flow; minimum 1/(π r) "
         "at α = 0). Over a finite run the density is 1/(t_end·|dθ/dt|) on the angles actually swept.", "",
         "| K | ibsweep θ(t_end) ° | thin rod θ(t_end) ° | Jeffery r = 60 θ(t_end) ° | Jeffery r = 10 θ(t_end) ° | "
         "best-fit r (θ(t) least squares) | rms misfit ° (best r / thin rod) | K_eff/K: whole run / last 0.5 | "
         "ibsweep half-turns | max length error % |", "|---|---|---|---|---|---|---|---|---|---|"]
for K, d in res.items():
    r = d["row"]; T = r["t_end"]; th0 = r["angle"]
    rbest = d["r_best"]
    lines.append(f"| {K:g} | {d['th_end']:.3f} | {jeff_theta(T, th0, K, None):.3f} | {jeff_theta(T, th0, K, 60.0):.3f} | "
                 f"{jeff_theta(T, th0, K, 10.0):.1f} | {'≥ 1e4 (no finite r)' if rbest > 9000 else f'{rbest:.0f}'} | "
                 f"{d['rms_best']:.3f} / {d['rms_thin']:.3f} | "
                 f"{d['keff']/K:.3f} / {d['keff_late']/K:.3f} | {r['tumbling_half_turns']} | {r['max_length_error_pct']:.2f} |")
lines += ["", "K_eff is defined by cot θ(t_end) − cot θ₀ = K_eff·t_end (the thin-rod law with K replaced; 'last 0.5' uses θ(t_end − 0.5) in place of θ₀). "
          "A finite-r ellipse always turns *faster* than the thin rod at θ < 45° (the difference in dθ/dt is "
          "K cos 2θ/(r² + 1) > 0), so K_eff/K < 1 cannot be fitted by any r.", "",
          "Time-at-angle in the thesis's 5° bins of α (fraction of the run in each bin; only non-empty bins listed):", "",
          "| K | ibsweep (`angle_distribution.parquet`) | Jeffery r = 60 from the same α₀ over the run | thesis eq. 4.24, r_e = 60, from α = 0 (vertical) over the run |",
          "|---|---|---|---|"]
def fmt(bins, lo=0.0, w=5.0, cut=0.005):
    parts = [f"{lo + k*w:g}–{lo + (k+1)*w:g}°: {100*f:.1f} %" for k, f in enumerate(bins) if f >= cut]
    rest = 1 - sum(f for f in bins if f >= cut)
    return "; ".join(parts) + (f"; other bins {100*rest:.1f} %" if rest > 0.0005 else "")
for K, d in res.items():
    # ibsweep file is in θ bins; α = 90 − θ, folded into [0, 180)
    sim_bins = [0.0] * 36
    for b in d["ad"]:
        a_lo = (90.0 - b["theta_hi_deg"]) % 180.0
        sim_bins[int(round(a_lo / 5.0)) % 36] += b["fraction"]
    lines.append(f"| {K:g} | {fmt(sim_bins)} | {fmt(hist(d['a_mod']['r = 60'], 0, 180, 5))} | {fmt(hist(d['a_th'], 0, 180, 5))} |")
lines += ["", "Whole Jeffery orbits (independent of K and of the start), bins ≥ 2 %: r = 60: " + fmt(full_orbit_bins(60.0, 0, 180, 5), cut=0.02)
          + ". r = 10: " + fmt(full_orbit_bins(10.0, 0, 180, 5), cut=0.02) + "."]
with open(f"{out}/jeffery_phi.md", "w") as fh:
    fh.write("\n".join(lines) + "\n")

# --- figure (SVG, no plotting library needed): φ(α) in 0.1° bins near alignment ---------
W, H, M = 330, 260, 48
lo, hi, w = 84.0, 91.0, 0.1
colours = {"ibsweep": "#000000", "thin rod (r = ∞)": "#1f77b4", "r = 60": "#d62728", "r = 10": "#2ca02c",
           "thesis eq. 4.24 (r = 60, from α = 0)": "#ff7f0e"}
svg = [f'<svg xmlns="http://www.w3.org/2000/svg" width="{3*W+20}" height="{H+80}" font-family="sans-serif" font-size="11">',
       '<rect width="100%" height="100%" fill="white"/>',
       f'<text x="{(3*W+20)/2}" y="16" text-anchor="middle" font-size="13">Time at angle φ(α), rigid filament L = {r0["L"]}, Kb = {r0["Kb"]:g} '
       f'({r0["nx"]}×{r0["ny"]}, t = {r0["t_end"]:g}); 0.1° bins, % of the run per degree</text>']
for p, (K, d) in enumerate(res.items()):
    ox = 10 + p * W; oy = 30
    curves = {"ibsweep": hist(d["a_sim"], lo, hi, w)}
    for k in ("thin rod (r = ∞)", "r = 60", "r = 10"):
        curves[k] = hist(d["a_mod"][k], lo, hi, w)
    curves["thesis eq. 4.24 (r = 60, from α = 0)"] = hist(d["a_th"], lo, hi, w)
    ymax = max(max(c) for c in curves.values()) / w * 100 * 1.08
    X = lambda a: ox + M + (a - lo) / (hi - lo) * (W - M - 10)
    Y = lambda v: oy + H - 30 - v / ymax * (H - 60)
    svg.append(f'<rect x="{X(lo)}" y="{Y(ymax)}" width="{X(hi)-X(lo)}" height="{Y(0)-Y(ymax)}" fill="none" stroke="#444"/>')
    svg.append(f'<text x="{(X(lo)+X(hi))/2}" y="{oy+8}" text-anchor="middle" font-size="12">K = {K:g}</text>')
    for a in range(int(lo), int(hi) + 1):
        svg.append(f'<line x1="{X(a)}" y1="{Y(0)}" x2="{X(a)}" y2="{Y(0)+4}" stroke="#444"/><text x="{X(a)}" y="{Y(0)+15}" text-anchor="middle">{a}</text>')
    step = 10 ** math.floor(math.log10(ymax / 4)); step *= 5 if ymax / step > 20 else (2 if ymax / step > 8 else 1)
    v = 0.0
    while v <= ymax:
        svg.append(f'<line x1="{X(lo)-4}" y1="{Y(v)}" x2="{X(lo)}" y2="{Y(v)}" stroke="#444"/><text x="{X(lo)-6}" y="{Y(v)+4}" text-anchor="end">{v:g}</text>')
        v += step
    svg.append(f'<text x="{(X(lo)+X(hi))/2}" y="{Y(0)+28}" text-anchor="middle">α (° from vertical)</text>')
    for name, c in curves.items():
        pts = []
        for k, f in enumerate(c):
            y = Y(f / w * 100)
            pts += [f"{X(lo + k*w):.1f},{y:.1f}", f"{X(lo + (k+1)*w):.1f},{y:.1f}"]
        dash = ' stroke-dasharray="4,3"' if name != "ibsweep" else ""
        wdt = 2.2 if name == "ibsweep" else 1.3
        svg.append(f'<polyline points="{" ".join(pts)}" fill="none" stroke="{colours[name]}" stroke-width="{wdt}"{dash}/>')
x = 20
for name, col in colours.items():
    y = H + 62
    dash = ' stroke-dasharray="4,3"' if name != "ibsweep" else ""
    label = name if name in ("ibsweep", "thin rod (r = ∞)") or name.startswith("thesis") else f"Jeffery {name}"
    svg.append(f'<line x1="{x}" y1="{y-4}" x2="{x+24}" y2="{y-4}" stroke="{col}" stroke-width="2"{dash}/><text x="{x+28}" y="{y}">{label}</text>')
    x += 28 + 6.2 * len(label) + 22
svg.append(f'<text x="20" y="{H+76}" font-size="10">Models start at the simulation\'s α₀ = {90-r0["angle"]:g}° except the thesis curve (eq. 4.24 starts vertical; only its part in this window shows). '
           'Mass outside 84–91° is not drawn.</text>')
svg.append("</svg>")
with open(f"{out}/jeffery_phi.svg", "w") as fh:
    fh.write("\n".join(svg) + "\n")
print("jeffery_phi.{md,svg} written")
PY
fi

if have "$oc"; then
rm -f "$out"/data/orbit_classes_42_*.csv
python3 - "$oc" "$occ" "$out" <<'PY'
# Orbit classes of one free filament, L = 0.1, 42 cases (thesis Fig. 4.10), Peskin vs cosine.
import csv, math, os, sys
from collections import Counter
import pyarrow.parquet as pq
oc, occ, out = sys.argv[1:]
sets = {"peskin": pq.read_table(f"{oc}/summary.parquet").to_pylist()}
if occ and os.path.isfile(f"{occ}/summary.parquet"):
    sets["cosine"] = pq.read_table(f"{occ}/summary.parquet").to_pylist()
BOUNDS = (0.16, 1.31, 10.67)  # thesis §4.3.2: rigid | springy | C | complex
def thesis_class(v):
    return "rigid" if v < BOUNDS[0] else "springy" if v < BOUNDS[1] else "C" if v < BOUNDS[2] else "complex"
def contraction_band(c):  # thesis §7.3.1 contraction levels (ch. 7): rigid ≈ 0, springy ≈ 0.3, C ≈ 0.7 (> 0.5), complex > 0.8
    return "< 0.1" if c < 0.1 else "0.1–0.5" if c < 0.5 else "0.5–0.8" if c < 0.8 else "> 0.8"
ORDER = ["rigid", "springy", "C", "S", "complex"]
key = lambda r: (r["K"], -r["Kb"])
for s in sets.values():
    s.sort(key=key)
r0 = sets["peskin"][0]
lines = ["# Orbit classes of a single free filament vs VFF (thesis Fig. 4.10): Peskin and cosine kernels", "",
         "Sources: " + ", ".join(f"`{p}/summary.parquet` ({k}, {len(sets[k])} cases)" for k, p in (("peskin", oc), ("cosine", occ)) if k in sets) + ". "
         f"Settings: L = {r0['L']}, {r0['nx']}×{r0['ny']} (h = {r0['Ly']/r0['ny']:.4g}), N = {r0['N']} (ds/h = {r0['L']/(r0['N']-1)/(r0['Ly']/r0['ny']):.2f}), "
         f"{r0['scheme']}, dt = {r0['dt_used']:g}, t = {r0['t_end']:g}, Re = {r0['Re']:g}, Ks = {r0['Ks']:g}, θ₀ = {r0['angle']:g}°.", "",
         f"Thesis boundaries (§4.3.2): rigid | springy | C | complex at VFF = {', '.join(map(str, BOUNDS))}. "
         "'Thesis class' below is what those boundaries give at each case's VFF = K·L³/(Re·Kb).", "",
         "| class | thesis boundaries at these 42 VFF | " + " | ".join(f"ibsweep {k}" for k in sets) + " |",
         "|---|---|" + "---|" * len(sets)]
tc = Counter(thesis_class(r["VFF"]) for r in sets["peskin"])
cc = {k: Counter(r["orbit_class"] for r in s) for k, s in sets.items()}
for c in ORDER:
    lines.append(f"| {c} | {tc.get(c, 0)} | " + " | ".join(str(cc[k].get(c, 0)) for k in sets) + " |")
lines += ["", "Fractional contraction 1 − min d_ee/L in the thesis's ch. 7 bands (rigid ≈ 0, springy ≈ 0.3, C > 0.5, complex > 0.8):", "",
          "| contraction | " + " | ".join(sets) + " |", "|---|" + "---|" * len(sets)]
for b in ("< 0.1", "0.1–0.5", "0.5–0.8", "> 0.8"):
    lines.append(f"| {b} | " + " | ".join(str(sum(contraction_band(r["contraction"]) == b for r in s)) for s in sets.values()) + " |")
lines += ["", "Other measures over the 42 cases:", "", "| measure | " + " | ".join(sets) + " |", "|---|" + "---|" * len(sets)]
def agg(f):
    return " | ".join(f(s) for s in sets.values())
lines.append("| cases with ≥ 1 half-turn | " + agg(lambda s: str(sum(r["tumbling_half_turns"] > 0 for r in s))) + " |")
lines.append("| max half-turns | " + agg(lambda s: str(max(r["tumbling_half_turns"] for r in s))) + " |")
lines.append("| min over cases of min β ° | " + agg(lambda s: f"{min(r['min_beta_deg'] for r in s):.1f}") + " |")
lines.append("| median / largest max length error % | " + agg(lambda s: f"{sorted(r['max_length_error_pct'] for r in s)[len(s)//2]:.1f} / {max(r['max_length_error_pct'] for r in s):.1f}") + " |")
lines.append("| status | " + agg(lambda s: ", ".join(f"{k} {v}" for k, v in Counter(r["status"] for r in s).items())) + " |")
lines += ["", "Per case (class, min β °, contraction, half-turns, final θ °):", "",
          "| K | Kb | VFF | thesis class | " + " | ".join(sets) + " |", "|---|---|---|---|" + "---|" * len(sets)]
byk = {k: {(r["K"], r["Kb"]): r for r in s} for k, s in sets.items()}
for r in sets["peskin"]:
    cells = []
    for k in sets:
        q = byk[k].get((r["K"], r["Kb"]))
        cells.append("—" if q is None else f"{q['orbit_class']}, {q['min_beta_deg']:.1f}, {q['contraction']:.3f}, {q['tumbling_half_turns']}, {q['final_theta_deg']:.1f}")
    lines.append(f"| {r['K']:g} | {r['Kb']:g} | {r['VFF']:.3g} | {thesis_class(r['VFF'])} | " + " | ".join(cells) + " |")
with open(f"{out}/orbit_classes_42.md", "w") as fh:
    fh.write("\n".join(lines) + "\n")
# CSVs for the regime plots, one per kernel, plus the thesis's boundaries applied to the same cases.
cols = ("K", "Kb", "VFF", "orbit_class", "contraction", "min_beta_deg", "tumbling_half_turns", "full_rotations", "max_length_error_pct")
for k, s in list(sets.items()) + [("thesis", [dict(r, orbit_class=thesis_class(r["VFF"])) for r in sets["peskin"]])]:
    with open(f"{out}/data/orbit_classes_42_{k}.csv", "w", newline="") as fk:
        wk = csv.writer(fk)
        wk.writerow(cols)
        for r in s:
            wk.writerow([r[c] for c in cols])
print("orbit_classes_42.md written")
PY
res=$(python3 -c 'import sys, pyarrow.parquet as pq
r = pq.read_table(sys.argv[1], columns=["nx", "ny"]).to_pylist()[0]
print("%d×%d" % (r["nx"], r["ny"]))' "$oc/summary.parquet")
for k in peskin cosine thesis; do
  [[ -f $out/data/orbit_classes_42_$k.csv ]] || continue
  if [[ $k == thesis ]]; then t="thesis boundaries (VFF 0.16 / 1.31 / 10.67) at the same 42 cases"
  else t="L=0.1, one filament, $k kernel ($res, t=3): orbit class over VFF and Kb"; fi
  "$bin" plot regime "$out/data/orbit_classes_42_$k.csv" --x VFF --class orbit_class --by Kb --logx --logy \
    --title "$t" -o "$out/orbit_classes_42_$k.png" >/dev/null
  [[ $k == thesis ]] && continue
  "$bin" plot regime "$out/data/orbit_classes_42_$k.csv" --x VFF --class orbit_class --by contraction --logx \
    --title "L=0.1, one filament, $k kernel ($res): fractional contraction over VFF" -o "$out/orbit_classes_42_${k}_contraction.png" >/dev/null
done
fi

if [[ -n $mo ]] && have "$mo/L1.0"; then
python3 - "$mo" "$out" <<'PY'
# Membrane bump experiment: Hy = 0.5, Kb = 0.1, initial half-sine bump of 1 % of L.
import csv, sys
import pyarrow.parquet as pq
mo, out = sys.argv[1:]
Ls = [0.75, 1.0, 1.25]
ts = {L: pq.read_table(f"{mo}/L{L}/timeseries.parquet").to_pydict() for L in Ls}
sm = {L: pq.read_table(f"{mo}/L{L}/summary.parquet").to_pylist()[0] for L in Ls}
n = min(len(ts[L]["t"]) for L in Ls)
with open(f"{out}/data/membrane_bump.csv", "w", newline="") as fh:
    w = csv.writer(fh)
    w.writerow(["t"] + [f"bump_rel_L{L}" for L in Ls] + [f"q_ratio_L{L}" for L in Ls])
    for i in range(n):
        w.writerow([ts[Ls[0]]["t"][i]] + [(ts[L]["membrane_y_mid"][i] - 0.5) / (sm[L]["bump"] * L) for L in Ls]
                   + [ts[L]["q_bottom"][i] / ts[L]["q_top"][i] for L in Ls])
r0 = sm[1.0]
lines = ["# Membrane bump experiment (§6.3.2 self-excited oscillation): Hy = 0.5, Kb = 0.1", "",
         f"Sources: `{mo}/L<L>/summary.parquet` and `timeseries.parquet`. Settings: {r0['nx']}×{r0['ny']}, N = {r0['N']}, {r0['scheme']}, "
         f"dt = {r0['dt']:g}, t = {r0['t_end']:g}, Ks = {r0['Ks']:g}, initial half-sine bump of amplitude {r0['bump']:g}·L (mid-point at 0.5 + {r0['bump']:g}·L).", "",
         "Deflection d = y_mid − 0.5 relative to its initial value d₀ = bump·L:", "",
         "| L | d/d₀ at t = 0.5 | t = 1 | t = 2 | t = 3 | t = 4 | min d/d₀ (at t) | sign changes of d | self_excited | rel. amplitude | thesis |",
         "|---|---|---|---|---|---|---|---|---|---|---|"]
thesis = {0.75: "settles in a permanently deformed state", 1.0: "self-excited oscillation", 1.25: "self-excited oscillation"}
for L in Ls:
    t = ts[L]["t"]; d = [(y - 0.5) / (sm[L]["bump"] * L) for y in ts[L]["membrane_y_mid"]]
    at = lambda tt: d[min(range(len(t)), key=lambda k: abs(t[k] - tt))]
    kmin = min(range(len(d)), key=lambda k: d[k])
    sc = sum((a > 0) != (b > 0) for a, b in zip(d, d[1:]))
    lines.append(f"| {L} | " + " | ".join(f"{at(x):+.3f}" for x in (0.5, 1, 2, 3, 4)) +
                 f" | {d[kmin]:+.3f} ({t[kmin]:.2f}) | {sc} | {sm[L]['self_excited']} | {sm[L]['oscillation_rel_amplitude']:.2g} | {thesis[L]} |")
with open(f"{out}/membrane_bump.md", "w") as fh:
    fh.write("\n".join(lines) + "\n")
print("membrane_bump.md written")
PY
"$bin" plot series "$out/data/membrane_bump.csv" --y bump_rel_L0.75,bump_rel_L1.0,bump_rel_L1.25 \
  --y2 q_ratio_L0.75,q_ratio_L1.0,q_ratio_L1.25 -o "$out/membrane_bump.png" >/dev/null
fi
find "$out" -maxdepth 1 \( -name '*.png' -o -name '*.svg' \) | sort | sed 's/^/  /'
if [[ -n $place ]]; then python3 scripts/thesis_place.py "$out" results/thesis; fi
