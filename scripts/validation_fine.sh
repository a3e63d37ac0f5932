#!/usr/bin/env bash
# Third resolution for chapters 6 and 7 of results/VALIDATION.md: the 512×128 subsets beside
# the same cases of the 256×64 (default) and 128×32 (coarse) campaigns. Table extraction only:
# it runs no simulation.
#
# Usage: scripts/validation_fine.sh
#   MBF=runs/membrane_fine MB=runs/membrane MBC=runs/membrane_coarse
#   TFF=runs/two_filaments_fine TF=runs/two_filaments TFC=runs/two_filaments_coarse
#   OCF=runs/orbit_classes_fine OC=runs/orbit_classes_256 JFF=runs/jeffery_fine JF=runs/jeffery
#   OUT=DIR (default: filed by chapter under results/thesis/ch4, ch6, ch7)
# The subsets are made by
#   ibsweep run sweeps/membrane_fine.toml --out runs/membrane_fine
#   ibsweep run sweeps/two_filaments_fine.toml --out runs/two_filaments_fine
#   ibsweep run sweeps/orbit_classes_fine.toml --out runs/orbit_classes_fine
#   ibsweep run sweeps/jeffery_fine.toml --out runs/jeffery_fine
set -euo pipefail
cd "$(dirname "$0")/.."
# Without OUT the files are written to a scratch folder, then filed by chapter.
if [[ -n ${OUT:-} ]]; then out=$OUT; place=; else out=$(mktemp -d); place=1; fi
mkdir -p "$out"
python3 - "${MBF:-runs/membrane_fine}" "${MB:-runs/membrane}" "${MBC:-runs/membrane_coarse}" \
  "${TFF:-runs/two_filaments_fine}" "${TF:-runs/two_filaments}" "${TFC:-runs/two_filaments_coarse}" \
  "${OCF:-runs/orbit_classes_fine}" "${OC:-runs/orbit_classes_256}" "${JFF:-runs/jeffery_fine}" "${JF:-runs/jeffery}" \
  "$out" <<'PY'
import math, os, sys
import pyarrow.parquet as pq

mbf, mb, mbc, tff, tf, tfc, ocf, oc, jff, jf, out = sys.argv[1:]

def load(d):
    p = f"{d}/summary.parquet"
    return pq.read_table(p).to_pylist() if os.path.exists(p) else None

def match(rows, r, keys):
    for o in rows or []:
        if all(abs(o[k] - r[k]) <= 1e-12 * max(1.0, abs(r[k])) for k in keys):
            return o
    return None

def res(rows):
    r = rows[0]
    return f"{r['nx']}×{r['ny']}"

def change(a, b):
    return "—" if a is None or b is None or b == 0 else f"{100 * (a - b) / abs(b):+.1f} %"

if load(mbf):
    fine, mid, coarse = load(mbf), load(mb), load(mbc)
    TH = {(0.75, 0.1): 7.8025, (0.75, 1.0): 0.0525, (1.0, 0.1): 13.4948, (1.0, 1.0): 1.2443,
          (1.25, 0.1): 14.7572, (1.25, 1.0): 12.3791, (1.25, 10.0): 0.0160}
    lines = ["# Membrane at three resolutions (Hy = 0.25)", "",
             f"Sources: `{mbf}` ({res(fine)}, N = {fine[0]['N']}), `{mb}` ({res(mid)}, N = {mid[0]['N']}), "
             f"`{mbc}` ({res(coarse)}, N = {coarse[0]['N']}, t = {coarse[0]['t_end']:g}). "
             f"Fine and default: {fine[0]['scheme']}, dt = {fine[0]['dt']:g}, t = {fine[0]['t_end']:g}.", "",
             "| L | Kb | thesis % length change | % change: 128×32 / 256×64 / 512×128 | Q_b/Q_t: 128×32 / 256×64 / 512×128 | Q_b/Q_t change 256→512 | max ε % 512×128 | wall s 512×128 |",
             "|---|---|---|---|---|---|---|---|"]
    for r in sorted(fine, key=lambda r: (r["L"], r["Kb"])):
        m, c = match(mid, r, ["L", "Hy", "Kb"]), match(coarse, r, ["L", "Hy", "Kb"])
        pct = " / ".join("—" if x is None else f"{x['length_change_pct']:.4f}" for x in (c, m, r))
        q = " / ".join("—" if x is None else f"{x['flow_rate_ratio']:.4f}" for x in (c, m, r))
        lines.append(f"| {r['L']:g} | {r['Kb']:g} | {TH.get((r['L'], r['Kb']), '—')} | {pct} | {q} | "
                     f"{change(r['flow_rate_ratio'], m and m['flow_rate_ratio'])} | {r['max_length_error_pct']:.3f} | {r['wall_seconds']:.0f} |")
    with open(f"{out}/mb_three_resolutions.md", "w") as fh:
        fh.write("\n".join(lines) + "\n")
    print("mb_three_resolutions.md written")

if load(tff):
    fine, mid, coarse = load(tff), load(tf), load(tfc)
    lines = ["# Two filaments at three resolutions (filament 1)", "",
             f"Sources: `{tff}` ({res(fine)}, N = {fine[0]['N']}, {fine[0]['scheme']}, dt = {fine[0]['dt']:g}), "
             f"`{tf}` ({res(mid)}, N = {mid[0]['N']}, {mid[0]['scheme']}, dt = {mid[0]['dt']:g}), "
             f"`{tfc}` ({res(coarse)}, N = {coarse[0]['N']}, {coarse[0]['scheme']}, dt = {coarse[0]['dt']:g}); t = {fine[0]['t_end']:g}.", "",
             "Each cell is 128×32 / 256×64 / 512×128.", "",
             "| L | K | Kb | VFF | class | min β (°) | contraction | half-turns | full rotations | Δx₁ | final separation | max ε % |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|"]
    def cell(xs, key, fmt):
        return " / ".join("—" if x is None or x.get(key) is None else fmt(x[key]) for x in xs)
    for r in sorted(fine, key=lambda r: (r["L"], -r["K"], r["Kb"])):
        xs = [match(coarse, r, ["L", "K", "Kb"]), match(mid, r, ["L", "K", "Kb"]), r]
        lines.append(
            f"| {r['L']:g} | {r['K']:g} | {r['Kb']:g} | {r['VFF']:.3g} | {cell(xs, 'f1_orbit_class', str)} | "
            f"{cell(xs, 'f1_min_beta_deg', lambda v: f'{v:.1f}')} | {cell(xs, 'f1_contraction', lambda v: f'{v:.2f}')} | "
            f"{cell(xs, 'f1_tumbling_half_turns', str)} | {cell(xs, 'f1_full_rotations', lambda v: f'{v:.2f}')} | "
            f"{cell(xs, 'f1_x_displacement', lambda v: f'{v:+.3f}')} | {cell(xs, 'final_separation', lambda v: f'{v:.3f}')} | "
            f"{cell(xs, 'f1_max_length_error_pct', lambda v: f'{v:.1f}')} |")
    lines += ["", f"Wall seconds at 512×128: " + ", ".join(f"{r['wall_seconds']:.0f}" for r in sorted(fine, key=lambda r: (r['L'], -r['K'], r['Kb']))) + "."]
    with open(f"{out}/tf_three_resolutions.md", "w") as fh:
        fh.write("\n".join(lines) + "\n")
    print("tf_three_resolutions.md written")

if load(ocf):
    fine, mid = load(ocf), load(oc)
    lines = ["# Single filament in shear: orbit-class subset and Jeffery rods at two resolutions", "",
             f"Sources: `{ocf}` ({res(fine)}, N = {fine[0]['N']}, dt = {fine[0]['dt']:g}) against `{oc}` "
             f"({res(mid)}, N = {mid[0]['N']}, dt = {mid[0]['dt']:g}); {fine[0]['scheme']}, t = {fine[0]['t_end']:g}, "
             f"{fine[0]['kernel']} kernel. Each cell is 256×64 / 512×128.", "",
             "| K | Kb | VFF | class | min β (°) | contraction | half-turns | final θ (°) | max ε % |",
             "|---|---|---|---|---|---|---|---|---|"]
    for r in sorted(fine, key=lambda r: r["VFF"]):
        xs = [match(mid, r, ["L", "K", "Kb"]), r]
        f = lambda key, fmt: " / ".join("—" if x is None else fmt(x[key]) for x in xs)
        lines.append(f"| {r['K']:g} | {r['Kb']:g} | {r['VFF']:.3g} | {f('orbit_class', str)} | {f('min_beta_deg', lambda v: f'{v:.1f}')} | "
                     f"{f('contraction', lambda v: f'{v:.2f}')} | {f('tumbling_half_turns', str)} | {f('final_theta_deg', lambda v: f'{v:.1f}')} | "
                     f"{f('max_length_error_pct', lambda v: f'{v:.1f}')} |")
    if load(jff):
        jfine, jmid = load(jff), load(jf)
        lines += ["", f"Jeffery rods (L = {jfine[0]['L']:g}, Kb = {jfine[0]['Kb']:g}, from θ₀ = 5°): `{jf}` / `{jff}`", "",
                  "| K | θ(t_end) (°) 256×64 / 512×128 | max ε % |", "|---|---|---|"]
        for r in sorted(jfine, key=lambda r: r["K"]):
            m = match(jmid, r, ["K"])
            lines.append(f"| {r['K']:g} | {m['final_theta_deg']:.3f} / {r['final_theta_deg']:.3f} | "
                         f"{m['max_length_error_pct']:.2f} / {r['max_length_error_pct']:.2f} |")
    lines += ["", "Wall seconds at 512×128: " + ", ".join(f"{r['wall_seconds']:.0f}" for r in sorted(fine, key=lambda r: r['VFF'])) + "."]
    with open(f"{out}/single_filament_two_resolutions.md", "w") as fh:
        fh.write("\n".join(lines) + "\n")
    print("single_filament_two_resolutions.md written")
PY
if [[ -n $place ]]; then python3 scripts/thesis_place.py "$out" results/thesis; fi
