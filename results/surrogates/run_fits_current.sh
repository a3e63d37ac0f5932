#!/usr/bin/env bash
# Issue 19: the fits of run_fits.sh repeated on the campaigns at the current defaults
# (256×64, result_version 2: results/campaigns/round2_defaults_{membrane,two_filaments}.parquet), with the
# prediction-interval coverage and, for the tumbling counts, the count models. Outputs go to
# results/surrogates/current/.
set -euo pipefail
cd "$(dirname "$0")/../.."
IB=${IB:-target/release/ibsweep}
OUT=results/surrogates/current
mkdir -p $OUT

$IB fit --table results/campaigns/round2_defaults_membrane.parquet --inputs L,Hy,Kb --log-inputs Kb \
  --target flow_rate_ratio --arch 10 --folds 5 --repeats 3 --filter status=done \
  --out $OUT/membrane_flow_rate_ratio.json --oof-out $OUT/membrane_flow_rate_ratio_oof.csv \
  2>&1 | tee $OUT/membrane_flow_rate_ratio.txt
$IB fit --table results/campaigns/round2_defaults_membrane.parquet --inputs L,Hy,Kb --log-inputs Kb \
  --target flow_rate_ratio --log-targets flow_rate_ratio --arch 10 --folds 5 --repeats 3 \
  --filter status=done --out $OUT/membrane_flow_rate_ratio_log.json \
  --oof-out $OUT/membrane_flow_rate_ratio_log_oof.csv \
  2>&1 | tee $OUT/membrane_flow_rate_ratio_log.txt
for f in membrane_flow_rate_ratio membrane_flow_rate_ratio_log; do
  results/surrogates/within_levels.sh $OUT/${f}_oof.csv 3 > $OUT/${f}_within_Hy.md
done
# f2's counts equal f1's in every case (the scene is symmetric), so one fit covers both.
$IB fit --table results/campaigns/round2_defaults_two_filaments.parquet --inputs L,K,Kb --log-inputs Kb \
  --target f1_tumbling_half_turns --arch 9,9,9 --folds 5 --repeats 3 --filter status=done \
  --out $OUT/two_filaments_f1.json --oof-out $OUT/two_filaments_f1_oof.csv \
  2>&1 | tee $OUT/two_filaments_f1.txt
