#!/usr/bin/env bash
# The surrogate fits on the campaigns at the converged scene
# defaults (issue 13; result_version 3): each body's width fixed in length units (Gaussian
# kernel), 256×64, on which `ibsweep converge` meets every campaign tolerance against 512×128
# but the t_sb of a few two-filament cases (results/convergence/*_gaussian*; README "Converged
# answers"):
#   results/campaigns/membrane.parquet        81 membranes, σ = 1/32, implicit
#   results/campaigns/two_filaments_thin.parquet   144 pairs, σ = 1/128 (the thesis's width by the orbit map), stokes
#   results/campaigns/two_filaments_converged.parquet   the same 144 at σ = 1/64 on 128×32, whose
#                                              filaments tumble more (a count worth fitting)
# Outputs: results/surrogates/converged/.
set -euo pipefail
cd "$(dirname "$0")/../.."
IB=${IB:-target/release/ibsweep}
OUT=results/surrogates/converged
mkdir -p $OUT
MB=results/campaigns/membrane.parquet
TF=results/campaigns/two_filaments_thin.parquet
TW=results/campaigns/two_filaments_converged.parquet

. results/surrogates/fits_common.sh
membrane_fits $MB
# Ch. 7 at σ = 1/128: the contraction (Figs. 7.4–7.9), the final separation (Figs.
# 7.20–7.22) and the tumbling count (137 of 144 pairs turn once). f2 mirrors f1.
fit two_filaments_f1_contraction $TF L,K,Kb Kb f1_contraction 9,9,9
fit two_filaments_final_separation $TF L,K,Kb Kb final_separation 9,9,9
fit two_filaments_f1_tumbling $TF L,K,Kb Kb f1_tumbling_half_turns 9,9,9
# Ch. 7 at σ = 1/64, where f1 turns more than once in 35 of 144 pairs
fit two_filaments_wide_f1_tumbling $TW L,K,Kb Kb f1_tumbling_half_turns 9,9,9
