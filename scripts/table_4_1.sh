#!/usr/bin/env bash
# Thesis Table 4.1: % length error of the tethered filament for the thesis's Ks/dt pairs
# (Kb = 1, 512×128, t = 1), beside the thesis's numbers. Writes results/table_4_1.md.
# Usage: scripts/table_4_1.sh [path/to/ibsweep]   (about 10 min per case on one core)
set -euo pipefail
bin=${1:-target/release/ibsweep}
out=${OUT:-runs/table_4_1}
mkdir -p "$out" results
rows=()
for spec in "1000 1e-4 7.35 peskin" "5000 1e-5 1.86 peskin" "7500 1e-5 2.64 peskin" "10000 1e-5 2.95 peskin" "5000 1e-5 1.86 cosine"; do
  set -- $spec
  dir="$out/Ks$1_dt$2_$4"
  "$bin" case tethered_filament --set nx=512 --set ny=128 --set N=100 --set scheme=explicit \
    --set Ks="$1" --set dt="$2" --set kernel="$4" --out "$dir" >/dev/null || true
  rows+=("$(python3 - "$dir" "$1" "$2" "$3" "$4" <<'PY'
import sys, pyarrow.parquet as pq
d, ks, dt, thesis, kernel = sys.argv[1:]
s = pq.read_table(f"{d}/summary.parquet").to_pylist()[0]
ts = pq.read_table(f"{d}/timeseries.parquet").to_pydict()
i = min(range(len(ts["t"])), key=lambda k: abs(ts["t"][k] - 0.6))
print(f"| {ks} | {dt} | {kernel} | {thesis} | {s['max_length_error_pct']:.2f} | {s['final_length_error_pct']:.2f} | {ts['theta_deg'][i]:.1f} | {s['status']} | {s['wall_seconds']:.0f} |")
PY
)")
done
{
  echo "# Thesis Table 4.1 — tethered filament, Kb = 1, 512×128, t = 1"
  echo
  echo "Command: \`scripts/table_4_1.sh\` (ibsweep $("$bin" --version | cut -d' ' -f2))."
  echo
  echo "| Ks | dt | kernel | thesis ε % | ibsweep max ε % | ibsweep ε(t=1) % | θ(0.6) ° | status | wall s |"
  echo "|---|---|---|---|---|---|---|---|---|"
  printf '%s\n' "${rows[@]}"
} > results/thesis/ch4/table_4_1.md
cat results/thesis/ch4/table_4_1.md
