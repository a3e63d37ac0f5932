#!/usr/bin/env bash
# Fits behind results/surrogates/REPORT.md (issue 5). Needs the two coarse campaigns:
#   target/release/ibsweep run sweeps/two_filaments_coarse.toml --out runs/two_filaments_coarse --jobs 1
#   target/release/ibsweep run sweeps/membrane_coarse.toml --out runs/membrane_coarse --jobs 1
set -euo pipefail
cd "$(dirname "$0")/../.."
IB=${IB:-target/release/ibsweep}
OUT=results/surrogates/coarse
mkdir -p $OUT

# Membrane: flow-rate ratio from L, Hy, ln Kb with the thesis's 3-10-1 network.
$IB fit --table runs/membrane_coarse/summary.parquet --inputs L,Hy,Kb --log-inputs Kb \
  --target flow_rate_ratio --arch 10 --folds 5 --repeats 3 --filter status=done \
  --out $OUT/membrane_flow_rate_ratio.json --oof-out $OUT/membrane_flow_rate_ratio_oof.csv \
  2>&1 | tee $OUT/membrane_flow_rate_ratio.txt

# The same with the network fitted to ln(flow_rate_ratio) (metrics still in ratio units).
$IB fit --table runs/membrane_coarse/summary.parquet --inputs L,Hy,Kb --log-inputs Kb \
  --target flow_rate_ratio --log-targets flow_rate_ratio --arch 10 --folds 5 --repeats 3 \
  --filter status=done --out $OUT/membrane_flow_rate_ratio_log.json \
  --oof-out $OUT/membrane_flow_rate_ratio_log_oof.csv \
  2>&1 | tee $OUT/membrane_flow_rate_ratio_log.txt

# Two filaments: tumbling counts of filament 1 and 2 from L, K, ln Kb with 3-9-9-9-1.
for f in 1 2; do
  $IB fit --table runs/two_filaments_coarse/summary.parquet --inputs L,K,Kb --log-inputs Kb \
    --target f${f}_tumbling_half_turns --arch 9,9,9 --folds 5 --repeats 3 --filter status=done \
    --out $OUT/two_filaments_f${f}.json --oof-out $OUT/two_filaments_f${f}_oof.csv \
    2>&1 | tee $OUT/two_filaments_f${f}.txt
done
