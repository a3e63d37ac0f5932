# Sourced by run_fits_converged.sh (not run on its own): the cross-
# validated fit it uses, and the membrane's two ratio fits with their within-Hy scores.
# Needs IB (the ibsweep binary) and OUT (the output folder) set by the caller.

fit() { # name table inputs log-inputs target arch [extra…]
  local name=$1 table=$2 inputs=$3 login=$4 target=$5 arch=$6
  shift 6
  $IB fit --table "$table" --inputs "$inputs" --log-inputs "$login" --target "$target" \
    --arch "$arch" --folds 5 --repeats 3 --filter status=done "$@" \
    --out $OUT/$name.json --oof-out $OUT/${name}_oof.csv 2>&1 | tee $OUT/$name.txt
}

membrane_fits() { # table: the flow-rate ratio raw and on ln, each scored within the Hy levels
  fit membrane_flow_rate_ratio "$1" L,Hy,Kb Kb flow_rate_ratio 10
  fit membrane_flow_rate_ratio_log "$1" L,Hy,Kb Kb flow_rate_ratio 10 --log-targets flow_rate_ratio
  for f in membrane_flow_rate_ratio membrane_flow_rate_ratio_log; do
    results/surrogates/within_levels.sh $OUT/${f}_oof.csv 3 > $OUT/${f}_within_Hy.md
  done
}
