#!/bin/sh
# Chapter 3 simulations behind results/thesis/ch3/, one process at a time.
# Each case is skipped if its summary exists, so a rerun only does what is missing.
# About 25 min in all (wall times in runs/wavy_steady/wall_times.txt).
set -e
cd "$(dirname "$0")/../.."          # the repository root
B=${IBSWEEP:-target/release/ibsweep}
W=runs/wavy_steady/wall_times.txt; mkdir -p runs/wavy_steady
one() { # out-folder, then --set arguments
  out=$1; shift
  [ -f "$out/summary.parquet" ] && return 0
  s=$(date +%s.%N)
  $B case wavy_channel "$@" --out "$out" > "$out.log" 2>&1
  echo "$out $(echo "$(date +%s.%N) - $s" | bc)" >> $W
}
# 1. the 50-case campaign at t = 2 (the scene default) and at t = 5
$B run sweeps/wavy_channel.toml --out runs/wavy_channel --jobs 1
$B run sweeps/wavy_channel_long.toml --out runs/wavy_channel_long --jobs 1
# 2. steadiness: t = 10 (and 20, 30) at 250×100, 501 wall points
for g in CC CT; do
  for Re in 20 1; do
    one runs/wavy_steady/${g}_A0.1_WL1_Re${Re}_t10 --set geometry=$g --set A=0.1 --set WL=1.0 --set Re=$Re --set t_end=10
  done
  one runs/wavy_steady/${g}_A0.14_WL1_Re20_t10 --set geometry=$g --set A=0.14 --set WL=1.0 --set Re=20 --set t_end=10
  one runs/wavy_steady/${g}_A0.1_WL2_Re20_t10 --set geometry=$g --set A=0.1 --set WL=2.0 --set Re=20 --set t_end=10
  one runs/wavy_steady/${g}_A0.1_WL0.5_Re20_t10 --set geometry=$g --set A=0.1 --set WL=0.5 --set Re=20 --set t_end=10
  one runs/wavy_steady/${g}_A0.06_WL1_Re20_t10 --set geometry=$g --set A=0.06 --set WL=1.0 --set Re=20 --set t_end=10
done
one runs/wavy_steady/straight_Re20_t10 --set geometry=straight --set Re=20 --set t_end=10
one runs/wavy_steady/CT_A0.1_WL1_Re20_t20 --set geometry=CT --set A=0.1 --set WL=1.0 --set Re=20 --set t_end=20
one runs/wavy_steady/CC_A0.1_WL1_Re1_t30 --set geometry=CC --set A=0.1 --set WL=1.0 --set Re=1 --set t_end=30 --fields vtk --field-interval 5
#    the same CC case with 251 wall points (spacing h in x instead of h/2)
for Re in 1 20; do
  one runs/wavy_steady/CC_A0.1_WL1_Re${Re}_t10_wp251 --set geometry=CC --set A=0.1 --set WL=1.0 --set Re=$Re --set t_end=10 --set wall_points=251 --fields vtk --field-interval 5
done
# 3. straight walls, Re sweep at t = 5 (250×100)
mkdir -p runs/wavy_straight runs/wavy_grid
for Re in 1 5 10 15 20; do
  one runs/wavy_straight/Re$Re --set geometry=straight --set Re=$Re --set t_end=5
done
# 4. grid convergence at t = 5: 125×50 (251 wall points) and 500×200 (1001), same wall-point
#    spacing per cell as the default 250×100 with 501; dt = 1e-3 throughout
for grid in "125 50 251" "500 200 1001"; do
  set -- $grid; nx=$1; ny=$2; wp=$3
  for Re in 1 20; do
    for g in CC CT; do
      one runs/wavy_grid/${g}_A0.1_WL1_Re${Re}_${nx}x${ny} --set geometry=$g --set A=0.1 --set WL=1.0 --set Re=$Re --set t_end=5 --set nx=$nx --set ny=$ny --set wall_points=$wp
    done
    one runs/wavy_grid/straight_Re${Re}_${nx}x${ny} --set geometry=straight --set Re=$Re --set t_end=5 --set nx=$nx --set ny=$ny --set wall_points=$wp
  done
done
echo "ch3 runs done"
