#!/bin/sh
# Chapter 3 tables and figures from the runs of run_ch3.sh (no simulation; a few seconds).
# Needs an ibsweep with `plot profile` (set IBSWEEP, default target/release/ibsweep).
set -e
cd "$(dirname "$0")/../.."
B=${IBSWEEP:-target/release/ibsweep}
O=results/thesis/ch3; D=$O/data
python3 scripts/ch3/steadiness.py > /dev/null
python3 scripts/ch3/tables.py > /dev/null
id() { grep "^$1 A=$2 WL=$3 Re=$4 " $D/case_ids_long.txt | cut -d' ' -f5; }
P() { echo runs/wavy_channel_long/cases/$(id "$@")/profiles.parquet; }
# Fig. 3.8: CC, WL = 1, A = 0.06 / 0.1 / 0.14, Re = 20, across crest and trough
$B plot profile $(P CC 0.06 1.0 20) $(P CC 0.1 1.0 20) $(P CC 0.14 1.0 20) --x y --y u_crest,u_trough \
  --label "A = 0.06" --label "A = 0.1" --label "A = 0.14" --ylabel u \
  --title "CC, WL = 1, Re = 20, t = 5 (250×100): u(y) at crest and trough (cf. Fig. 3.8)" -o $O/wavy_fig3.8_CC_profiles.png
# Fig. 3.9: CT, A = 0.1, WL = 0.5 / 1 / 2
$B plot profile $(P CT 0.1 0.5 20) $(P CT 0.1 1.0 20) $(P CT 0.1 2.0 20) --x y --y u_crest,u_trough \
  --label "WL = 0.5" --label "WL = 1" --label "WL = 2" --ylabel u \
  --title "CT, A = 0.1, Re = 20, t = 5 (250×100): u(y) at crest and trough (cf. Fig. 3.9)" -o $O/wavy_fig3.9_CT_profiles.png
# CC against CT at the same shape, and the straight channel with its exact profile
$B plot profile $(P CC 0.1 1.0 20) $(P CT 0.1 1.0 20) --x y --y u_crest,u_trough --label CC --label CT --ylabel u \
  --title "CC and CT, A = 0.1, WL = 1, Re = 20, t = 5: u(y)" -o $O/wavy_CC_vs_CT_profiles.png
$B plot profile runs/wavy_straight/Re20/profiles.parquet runs/wavy_grid/straight_Re20_125x50/profiles.parquet \
  runs/wavy_grid/straight_Re20_500x200/profiles.parquet $D/straight_exact.csv --x y --y u_inlet \
  --label "250×100" --label "125×50" --label "500×200" --label "exact (sharp walls)" --ylabel u \
  --title "Straight IB walls, Re = 20, t = 5: u(y) (cf. Fig. 3.2)" -o $O/wavy_straight_profile.png
# grid convergence of a CC profile
$B plot profile runs/wavy_grid/CC_A0.1_WL1_Re20_125x50/profiles.parquet $(P CC 0.1 1.0 20) \
  runs/wavy_grid/CC_A0.1_WL1_Re20_500x200/profiles.parquet --x y --y u_crest --label "125×50" --label "250×100" \
  --label "500×200" --ylabel "u at the crest station" --title "CC, A = 0.1, WL = 1, Re = 20, t = 5: grids" \
  -o $O/wavy_grid_CC_profile.png
# Figs. 3.10-3.11: max u against Re, straight and every wavy shape
for g in CC CT; do
  $B plot profile $D/maxu_straight.csv $D/maxu_${g}_A0.06_WL1.0.csv $D/maxu_${g}_A0.1_WL1.0.csv $D/maxu_${g}_A0.14_WL1.0.csv \
    $D/maxu_${g}_A0.1_WL0.5.csv $D/maxu_${g}_A0.1_WL2.0.csv --x Re --y max_u --points \
    --label straight --label "A = 0.06, WL = 1" --label "A = 0.1, WL = 1" --label "A = 0.14, WL = 1" \
    --label "A = 0.1, WL = 0.5" --label "A = 0.1, WL = 2" --ylabel "max u" \
    --title "$g: max u against Re, t = 5 (250×100) (cf. Fig. $([ $g = CC ] && echo 3.10 || echo 3.11))" \
    -o $O/wavy_max_u_vs_Re_$g.png
done
# steadiness: max u(t) to t = 10-30
S=$D/steady_
$B plot profile ${S}straight_Re20_t10.csv ${S}CC_A0.1_WL1_Re20_t10.csv ${S}CT_A0.1_WL1_Re20_t20.csv \
  ${S}CC_A0.1_WL1_Re1_t30.csv ${S}CC_A0.1_WL1_Re20_t10_wp251.csv ${S}CC_A0.1_WL1_Re1_t10_wp251.csv --x t --y max_u \
  --label "straight, Re = 20" --label "CC A = 0.1 WL = 1, Re = 20" --label "CT A = 0.1 WL = 1, Re = 20" \
  --label "CC A = 0.1 WL = 1, Re = 1" --label "CC Re = 20, 251 wall points" --label "CC Re = 1, 251 wall points" \
  --ylabel "max u" --title "Steadiness: max u against t (250×100, 501 wall points unless stated)" -o $O/wavy_steadiness.png
