#!/usr/bin/env bash
# Issue 19 item 5: the fits of run_fits_current.sh on the campaigns at the current code and
# defaults (result_version 3, 256×64): results/campaigns/round2_membrane.parquet (81 cases;
# the membrane's defaults did not change in round 3) and round3_two_filaments.parquet (144).
# Neither is converged in its observables (results/converge/, README "Converged answers"), so
# these fits describe the 256×64 model, not the continuum. Outputs: results/surrogates/round3/.
set -euo pipefail
cd "$(dirname "$0")/../.."
IB=${IB:-target/release/ibsweep}
OUT=results/surrogates/round3
mkdir -p $OUT
MB=results/campaigns/round2_membrane.parquet
TF=results/campaigns/round3_two_filaments.parquet

. results/surrogates/fits_common.sh
membrane_fits $MB
# Ch. 7: the tumbling count (143 of 144 cases turn once), the contraction (Figs. 7.4–7.9)
# and the final separation (Figs. 7.20–7.22). f2 mirrors f1.
fit two_filaments_f1_tumbling $TF L,K,Kb Kb f1_tumbling_half_turns 9,9,9
fit two_filaments_f1_contraction $TF L,K,Kb Kb f1_contraction 9,9,9
fit two_filaments_final_separation $TF L,K,Kb Kb final_separation 9,9,9
