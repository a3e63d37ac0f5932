#!/usr/bin/env bash
# Regenerates results/ from the committed sweeps and scripts, one topic at a time.
#
# Usage: scripts/regenerate_results.sh TOPIC|all [--dry-run]
#   TOPIC: campaigns thesis convergence speed surrogates figures verification stokeslet
#   thickness filter inextensible ends every_knob
#   IBSWEEP=path/to/ibsweep (default target/release/ibsweep, built if missing), JOBS=2.
# Campaigns and ladders run into runs/<name> (resumed, and cached by case id, so a second call
# recomputes nothing); their tables and figures are written over the files in results/.
# --dry-run prints the commands instead of running them.
# Cost per topic (2 cores): results/README.md. The topics thesis and surrogates read campaign
# folders that the campaigns topic makes (they run the campaigns they need themselves).
set -euo pipefail
cd "$(dirname "$0")/.."
topic=${1:?usage: scripts/regenerate_results.sh TOPIC|all [--dry-run]}
dry=${2:-}
B=${IBSWEEP:-target/release/ibsweep}
J=${JOBS:-2}
if [[ -z $dry && ! -x $B ]]; then cargo build --release; fi
export IBSWEEP=$B

x() { # run (or print) one command
  if [[ -n $dry ]]; then printf '%q ' "$@"; echo; else nice -n 10 "$@"; fi
}
campaign() { # NAME SWEEP [--set K=V …]: run the campaign into runs/NAME
  local name=$1 sweep=$2
  shift 2
  x "$B" run "$sweep" --out "runs/$name" --jobs "$J" --allow-failures "$@"
}
table() { # NAME SWEEP [--set …]: the campaign, then its summary as results/campaigns/NAME.parquet
  campaign "$@"
  x cp "runs/$1/summary.parquet" "results/campaigns/$1.parquet"
}
ladder() { # NAME SWEEP LADDER SUBSET [--set …]: a converge ladder into results/convergence/NAME
  local name=$1 sweep=$2 levels=$3 subset=$4
  shift 4
  x "$B" converge "$sweep" --ladder "$levels" --subset "$subset" --jobs "$J" \
    --out "runs/converge_$name" "$@"
  x mkdir -p "results/convergence/$name"
  x cp -r "runs/converge_$name/converge.md" "runs/converge_$name/converge.parquet" \
    "runs/converge_$name/charts" "results/convergence/$name/"
}
refined() { # RUN DEST SWEEP ARGS…: a `converge --refine` into runs/RUN, its tables copied to DEST
  local run=$1 dest=$2 sweep=$3
  shift 3
  x "$B" converge "$sweep" "$@" --jobs "$J" --no-figures --out "runs/$run"
  x mkdir -p "$dest"
  x cp "runs/$run/converge.md" "runs/$run/converge.parquet" "$dest/"
}
columns() { # DIR STEM COLS: the campaign DIR/STEM.toml into runs/STEM, its summary copied to
  # DIR/STEM.parquet and the columns COLS of it as DIR/STEM.md (scripts/columns_table.py)
  local dir=$1 stem=$2 cols=$3
  campaign "$stem" "$dir/$stem.toml"
  x cp "runs/$stem/summary.parquet" "$dir/$stem.parquet"
  x python3 scripts/columns_table.py "$dir/$stem.parquet" "$cols" --md "$dir/$stem.md"
}
# The 4-point line of points that the free scenes defaulted to before the fixed width.
LINE=(--set kernel=peskin --set kernel_sigma=0 --set spacing_filter=8)
G64=(--set kernel=gaussian --set kernel_sigma=0.015625)
G128=(--set kernel=gaussian --set kernel_sigma=0.0078125)

campaigns() {
  table orbit_classes sweeps/orbit_classes.toml
  table orbit_classes_no_bend_filter sweeps/orbit_classes_no_bend_filter.toml
  table orbit_classes_256 sweeps/orbit_classes_256.toml
  table orbit_classes_wide sweeps/orbit_classes_wide.toml
  table orbit_classes_cosine sweeps/orbit_classes_cosine.toml
  table orbit_classes_fine sweeps/orbit_classes_fine.toml
  table two_filaments sweeps/two_filaments.toml
  table two_filaments_n26 sweeps/two_filaments_n26.toml
  table two_filaments_thin sweeps/two_filaments_thin.toml
  table two_filaments_converged sweeps/two_filaments_converged.toml
  table two_filaments_coarse sweeps/two_filaments_coarse.toml
  table two_filaments_fine sweeps/two_filaments_fine.toml
  table membrane sweeps/membrane.toml
  table membrane_coarse sweeps/membrane_coarse.toml
  table membrane_fine sweeps/membrane_fine.toml
  table jeffery sweeps/jeffery.toml
  table jeffery_fine sweeps/jeffery_fine.toml
  table diatoms sweeps/diatoms.toml
  table diatoms_fine sweeps/diatoms_fine.toml
  table diatoms_gaussian_neg10 sweeps/diatoms.toml "${G64[@]}" --set angle=-10
  table oscillatory sweeps/oscillatory.toml
  table wavy_channel sweeps/wavy_channel.toml
  table wavy_channel_long sweeps/wavy_channel_long.toml
}

thesis() {
  for c in two_filaments membrane two_filaments_coarse membrane_coarse jeffery orbit_classes_256 \
    orbit_classes_cosine diatoms diatoms_fine oscillatory membrane_fine two_filaments_fine \
    orbit_classes_fine jeffery_fine; do
    campaign "$c" "sweeps/$c.toml"
  done
  campaign oscillatory_checks sweeps/oscillatory_checks.toml
  campaign diatoms_neg10 sweeps/diatoms.toml "${G64[@]}" --set angle=-10
  campaign orbit_line sweeps/orbit_classes_256.toml "${LINE[@]}"
  for L in 0.75 1.0 1.25; do
    x "$B" case membrane --set L=$L --set Hy=0.5 --set Kb=0.1 --set bump=0.01 \
      --out runs/membrane_osc/L$L
  done
  x scripts/ch3/run_ch3.sh
  x scripts/ch3/figures.sh
  x scripts/table_4_1.sh "$B"
  x scripts/table_4_2.sh "$B"
  x scripts/validation.sh "$B"
  x env TF=runs/two_filaments_coarse MB=runs/membrane_coarse OUT=results/thesis/coarse_128x32 \
    JF= OC= OCC= MO= scripts/validation.sh "$B"
  x scripts/validation_diatoms_oscillatory.sh "$B"
  x env DI=runs/diatoms_neg10 DIF= OS= OSC= OUT=results/thesis/ch4/converged/diatoms_neg10 \
    scripts/validation_diatoms_oscillatory.sh "$B"
  x scripts/validation_fine.sh
  # the orbit map's table (its header in results/thesis/ch4/converged/orbit_map.md is
  # written by hand, so the table goes to runs/ to be compared and copied)
  campaign orbit_classes_wide sweeps/orbit_classes_wide.toml
  if [[ -n $dry ]]; then
    echo "python3 scripts/orbit_readings.py line=runs/orbit_line sigma128=runs/orbit_classes_256" \
      "sigma64=runs/orbit_classes_wide > runs/orbit_map.md"
  else
    python3 scripts/orbit_readings.py line=runs/orbit_line sigma128=runs/orbit_classes_256 \
      sigma64=runs/orbit_classes_wide > runs/orbit_map.md
  fi
}

convergence() {
  ladder orbit_classes_gaussian_thin sweeps/orbit_classes_256.toml 256x64,512x128 6 "${G128[@]}" \
    --set spacing_filter=4
  ladder orbit_classes_gaussian sweeps/orbit_classes_256.toml 128x32,256x64,512x128 10 \
    "${G64[@]}" --set spacing_filter=4
  ladder two_filaments_ns_default sweeps/two_filaments_n26.toml 256x64,512x128 8
  ladder two_filaments_gaussian_thin sweeps/two_filaments_n26.toml 256x64,512x128 8 \
    --set scheme=stokes "${G128[@]}" --set spacing_filter=4
  ladder two_filaments_gaussian sweeps/two_filaments_n26.toml 128x32,256x64,512x128 8 \
    --set scheme=stokes "${G64[@]}" --set spacing_filter=4
  ladder membrane_gaussian sweeps/membrane.toml 128x32,256x64,512x128 6 \
    --set kernel=gaussian --set kernel_sigma=0.03125
  ladder diatoms_gaussian sweeps/diatoms.toml 128x64,256x128 3 "${G64[@]}"
  ladder diatoms_gaussian_seeded sweeps/diatoms.toml 128x64,256x128 3 "${G64[@]}" \
    --set seed_c=1e-3
  # the line of points, as it was the default when these ladders ran
  ladder orbit_classes sweeps/orbit_classes_256.toml 128x32,256x64,512x128 8 "${LINE[@]}" \
    --set scheme=implicit_cn
  ladder orbit_classes_stokes sweeps/orbit_classes_256.toml 128x32,256x64,512x128 8 "${LINE[@]}"
  ladder two_filaments sweeps/two_filaments_n26.toml 128x32,256x64,512x128 8 "${LINE[@]}"
  ladder two_filaments_4level sweeps/two_filaments_n26.toml 128x32,256x64,512x128,1024x256 2 \
    "${LINE[@]}"
  ladder two_filaments_tumbler sweeps/two_filaments_tumbler.toml 128x32,256x64,512x128 1
  ladder membrane sweeps/membrane.toml 128x32,256x64,512x128 6 --set kernel=peskin \
    --set kernel_sigma=0
  ladder orbit_classes_thick sweeps/orbit_classes_thick.toml 128x32,256x64,512x128 3
  ladder orbit_classes_thick_stokes sweeps/orbit_classes_thick.toml 128x32,256x64 3 \
    --set scheme=stokes
  ladder orbit_classes_thick_gaussian sweeps/orbit_classes_thick.toml 128x32,256x64 3 \
    --set scheme=stokes "${G64[@]}"
  ladder two_filaments_thick sweeps/two_filaments_thick.toml 128x32,256x64 8
  # the whole orbit map under the grid-free method, refined in dt (three levels), and the
  # two-filament N ladder under it on the cases that can fail
  x "$B" converge sweeps/orbit_classes_256.toml --set scheme=stokeslet \
    --refine dt=5e-4,2.5e-4,1.25e-4 --subset 42 --jobs "$J" \
    --out runs/converge_orbit_classes_stokeslet_dt
  x "$B" converge sweeps/two_filaments_n26.toml --set scheme=stokeslet --refine N=26,39,52 \
    --from results/campaigns/two_filaments_n26.parquet --subset 8 --jobs "$J" \
    --out runs/converge_two_filaments_stokeslet_n
  for l in orbit_classes_stokeslet_dt two_filaments_stokeslet_n; do
    x mkdir -p "results/convergence/$l"
    x cp -r "runs/converge_$l/converge.md" "runs/converge_$l/converge.parquet" \
      "runs/converge_$l/charts" "results/convergence/$l/"
  done
}

speed() {
  x "$B" bench --seconds 3
  x scripts/stability_maps.sh "$B"
  x scripts/stability_implicit.sh "$B"
  x scripts/accuracy.sh "$B"
  # Time to accuracy: the tables from the committed per-case summaries (printed; the prose
  # around them in each .md is written by hand). SLOW=1 first reruns the thesis-settings
  # cases of the orbit map (about 2 CPU-hours, one job); the others are listed in each .md.
  if [[ -n ${SLOW:-} ]]; then
    J=1 campaign tta_thesis results/speed/time_to_accuracy/thesis_settings.toml
    J=1 campaign tta_defaults results/speed/time_to_accuracy/defaults.toml
  fi
  local t=results/speed/time_to_accuracy c=results/convergence
  x python3 scripts/time_to_accuracy.py $t/thesis_settings_summary.parquet \
    results/campaigns/orbit_classes_256.parquet $c/orbit_classes_gaussian_thin/converge.parquet
  x python3 scripts/time_to_accuracy.py $t/two_filaments_thesis_settings_summary.parquet \
    $t/two_filaments_defaults_idle_summary.parquet $c/two_filaments_ns_default/converge.parquet
  x python3 scripts/time_to_accuracy.py $t/membrane_thesis_settings_summary.parquet \
    $t/membrane_defaults_idle_summary.parquet $c/membrane_gaussian/converge.parquet
}

surrogates() {
  campaign two_filaments_coarse sweeps/two_filaments_coarse.toml
  campaign membrane_coarse sweeps/membrane_coarse.toml
  x env IB="$B" results/surrogates/run_fits.sh
  x env IB="$B" results/surrogates/run_fits_converged.sh
}

figures() {
  campaign quick sweeps/quick.toml
  x "$B" plot regime runs/quick/summary.parquet --x VFF --class f1_orbit_class --by L --logx \
    -o results/figures/quick_regime.png
  x "$B" plot surface runs/quick/summary.parquet --x Kb --y L --z f1_min_beta_deg --logx \
    -o results/figures/quick_surface.png
  x "$B" report runs/quick --out results/figures/report_quick.html
  x "$B" case wavy_channel --set geometry=CT --set t_end=1 --out runs/wavy_ct --fields png
  x cp runs/wavy_ct/fields/vorticity_t001.000000.png results/figures/wavy_channel_CT_vorticity.png
}

verification() {
  if [[ -n $dry ]]; then echo "$B verify > results/verification/verify.txt"; return; fi
  nice -n 10 "$B" verify > results/verification/verify.txt
}

stokeslet() { # the second method and its comparison with IB (issue 34; results/stokeslet/)
  local r=results/stokeslet
  campaign orbit_sk sweeps/orbit_classes_stokeslet.toml
  x cp runs/orbit_sk/summary.parquet $r/orbit_classes_stokeslet.parquet
  campaign ly_sk $r/ly_ladder_stokeslet.toml
  x "$B" export runs/ly_sk --out $r/ly_ladder_stokeslet.csv
  local name
  for name in regime regime_channel; do
    campaign "$name" "$r/$name.toml"
    x cp "runs/$name/summary.parquet" "$r/$name.parquet"
    x "$B" plot regime "$r/$name.parquet" --x VFF --class orbit_class --by L_over_a --logx \
      -o "$r/$name.png"
  done
  campaign ch_ib $r/channel_ib.toml
  campaign ch_sk $r/channel_stokeslet.toml
  campaign ch_lx $r/channel_lx_stokeslet.toml
  x cp runs/ch_ib/summary.parquet $r/channel_ib.parquet
  x cp runs/ch_sk/summary.parquet $r/channel_stokeslet.parquet
  x cp runs/ch_lx/summary.parquet $r/channel_lx_stokeslet.parquet
  x python3 scripts/stokeslet_channel.py runs/ch_ib runs/ch_sk runs/ch_lx \
    --md $r/channel_comparison.md
}

thickness() { # the σ table (issue 33 item 7; results/thickness/): reads results/campaigns too
  campaign orbit_sigma_sk sweeps/orbit_classes_sigma_stokeslet.toml
  x cp runs/orbit_sigma_sk/summary.parquet results/stokeslet/orbit_sigma_channel.parquet
  table orbit_classes_narrow sweeps/orbit_classes_narrow.toml
  table two_filaments_narrow sweeps/two_filaments_narrow.toml
  table membrane_sigma sweeps/membrane_sigma.toml
  x bash results/thickness/tables.sh
}

filter() { # the spacing filter as model or numerics (issue 33 item 3; results/filter/)
  campaign filter_sk results/filter/filter_stokeslet.toml
  campaign filter_ib results/filter/filter_ib.toml
  x cp runs/filter_sk/summary.parquet results/filter/filter_stokeslet.parquet
  x cp runs/filter_ib/summary.parquet results/filter/filter_ib.parquet
  x python3 scripts/filter_table.py runs/filter_sk runs/filter_ib --md results/filter/filter.md
}

inextensible() { # the filter replaced by a line tension, and both N ladders (results/inextensible/)
  local r=results/inextensible
  for s in orbit_inextensible orbit_filtered_n checks_inextensible ib_stiff; do
    campaign "inext_$s" "$r/$s.toml"
    x cp "runs/inext_$s/summary.parquet" "$r/$s.parquet"
  done
  # the N = 26, 31 rows below the constraint's spacing are committed, not rerun (now refused)
  campaign inext_relaxation_n "$r/relaxation_n.toml"
  x cp runs/inext_relaxation_n/summary.parquet "$r/relaxation_n.parquet"
  x python3 scripts/chain_order.py
  x python3 scripts/inextensible_table.py "$r/orbit_filtered_n.parquet" \
    "$r/orbit_inextensible.parquet" "$r/orbit_inextensible_below_guard.parquet" \
    --md "$r/orbit_n_ladders.md"
}

ends() { # the bending sum's end terms and the N ladders they converge (results/ends/)
  local r=results/ends
  for s in ends_ib ends_stokeslet ends_membrane orbit_trapezoid_stokeslet; do
    local name=ends_${s#ends_} # runs/ends_ib, …, runs/ends_orbit_trapezoid_stokeslet
    campaign "$name" "$r/$s.toml"
    x cp "runs/$name/summary.parquet" "$r/$s.parquet"
  done
  x "$B" converge sweeps/orbit_classes_256.toml --set bending_trapezoid=true \
    --refine N=26,36,51,76 \
    --subset 42 --jobs "$J" --no-figures --out runs/ends_orbit_ib
  x mkdir -p "$r/orbit_trapezoid_ib"
  x cp -r runs/ends_orbit_ib/converge.md runs/ends_orbit_ib/converge.parquet \
    runs/ends_orbit_ib/charts "$r/orbit_trapezoid_ib/"
  for t in trapezoid interior; do
    local sets=()
    [[ $t == trapezoid ]] && sets=(--set bending_trapezoid=true)
    x "$B" converge sweeps/two_filaments_n26.toml "${sets[@]}" --refine N=26,39,52 \
      --from results/campaigns/two_filaments_n26.parquet --subset 8 --jobs "$J" --no-figures \
      --out "runs/ends_two_ib_$t"
    x mkdir -p "$r/two_filaments_$t"
    x cp -r "runs/ends_two_ib_$t/converge.md" "runs/ends_two_ib_$t/converge.parquet" \
      "$r/two_filaments_$t/"
  done
  # the points following the body: ds = c·σ for every L, with the end terms
  x "$B" converge sweeps/two_filaments_n26.toml --set bending_trapezoid=true --set N=0 \
    --refine point_spacing=0.51,0.38,0.26 --from results/campaigns/two_filaments_n26.parquet \
    --subset 8 --jobs "$J" --no-figures --out runs/ends_two_ib_spacing
  x mkdir -p "$r/two_filaments_spacing"
  x cp runs/ends_two_ib_spacing/converge.md runs/ends_two_ib_spacing/converge.parquet \
    "$r/two_filaments_spacing/"
  # the grid column at the N-converged setting (the 1024×256 level ≈ 20 min per case)
  x "$B" converge "$r/orbit_h_trapezoid.toml" --ladder 256x64,512x128,1024x256 --subset 4 \
    --jobs "$J" --no-figures --out runs/ends_orbit_h
  x mkdir -p "$r/orbit_h_trapezoid"
  x cp -r runs/ends_orbit_h/converge.md runs/ends_orbit_h/converge.parquet \
    runs/ends_orbit_h/charts "$r/orbit_h_trapezoid/"
  x python3 scripts/chain_order.py
  x python3 scripts/ends_table.py "$r/ends_ib.parquet" "$r/ends_stokeslet.parquet" --md "$r/ends.md"
  x python3 scripts/ends_table.py results/campaigns/orbit_classes_256.parquet \
    runs/ends_orbit_ib/N=26 runs/ends_orbit_ib/N=36 runs/ends_orbit_ib/N=51 \
    runs/ends_orbit_ib/N=76 results/inextensible/orbit_filtered_n.parquet \
    "$r/orbit_trapezoid_stokeslet.parquet" --md "$r/orbit_map.md"
}

contact_in_range() { # OUT.md: the 38 pairs within the contact range at 3e5 and 3e6 against 1e6
  local r=results/every_knob
  if [[ -n $dry ]]; then echo "(contact_in_range: two every_knob_table.py two tables) > $1"; return; fi
  {
    echo "# The contact strength on the 38 pairs of the ch. 7 campaign that come within its range"
    echo
    echo "Made by \`scripts/regenerate_results.sh every_knob\` (\`scripts/every_knob_table.py two\`)"
    echo "from results/campaigns/two_filaments.parquet (strength 1e6) and"
    echo "$r/two_filaments_in_range.parquet ($r/two_filaments_in_range.toml); the other 106 pairs"
    echo "never come within the range and are unchanged at any strength. Wall seconds are each"
    echo "case's own; the stop 49 runs at 3e5 and 3e6 shared the two cores with other runs."
    for s in 3e5 3e6; do
      echo; echo "## Strength $s"; echo
      python3 scripts/every_knob_table.py two results/campaigns/two_filaments.parquet \
        "$r/two_filaments_in_range.parquet@contact_strength=$s" --labels "1e6,$s"
    done
  } > "$1"
}

every_knob() { # the campaigns at settings converged in every knob (results/every_knob/)
  local r=results/every_knob
  x mkdir -p "$r"
  table two_filaments sweeps/two_filaments.toml
  table two_filaments_no_bend_filter sweeps/two_filaments_no_bend_filter.toml
  table orbit_classes sweeps/orbit_classes.toml
  table orbit_classes_no_bend_filter sweeps/orbit_classes_no_bend_filter.toml
  # with the bend filter: the grid (dt ∝ h), the bend filter's cutoff and dt alone on the 6
  # cases that can fail, the grid on the 6 that tumbled most without it, and N at L = 0.3
  refined two_every_knob_budget "$r/two_filaments_budget" sweeps/two_filaments.toml \
    --ladder 256x64,384x96,512x128 --refine bend_filter=8,4,2 --refine dt=5e-4,2.5e-4,1.25e-4 \
    --from runs/two_filaments/summary.parquet --subset 6
  refined two_every_knob_h_former "$r/two_filaments_h_former_tumblers" sweeps/two_filaments.toml \
    --ladder 256x64,384x96,512x128 --from runs/two_filaments_no_bend_filter/summary.parquet \
    --subset 6
  refined two_every_knob_n "$r/two_filaments_n" sweeps/two_filaments.toml \
    --refine point_spacing=0.51,0.38,0.26 --refine bend_filter=4,2,1 \
    --from runs/two_filaments/summary.parquet --subset 6
  refined two_every_knob_l03_n "$r/two_filaments_l03_n" "$r/two_filaments_l03_n.toml" \
    --refine point_spacing=0.51,0.38,0.26 --subset 4
  # the contact law's range and strength on the 8 cases that can fail, and the initial C seed
  refined two_every_knob_contact "$r/contact" sweeps/two_filaments.toml \
    --refine contact_gap=1,0.5,0.25 --refine contact_strength=3e5,1e6,3e6 \
    --from runs/two_filaments/summary.parquet --subset 8
  refined two_every_knob_seed "$r/two_filaments_seed" sweeps/two_filaments.toml \
    --refine seed_c=1.01e-3,1.001e-3,1e-3 --from runs/two_filaments/summary.parquet --subset 6
  # stop 47's settings (no bend filter): the spacing filter's cutoff down to 1σ
  refined two_every_knob_cutoff "$r/two_filaments_cutoff" sweeps/two_filaments_no_bend_filter.toml \
    --refine spacing_filter=4,2,1 --from runs/two_filaments_no_bend_filter/summary.parquet \
    --subset 6
  x python3 scripts/converge_stretch.py runs/two_every_knob_cutoff \
    --md "$r/two_filaments_cutoff/stretch.md"
  # with the bend filter (stop 49): h on two more L = 0.3 cases
  refined two_every_knob_l03_h_bend "$r/two_filaments_l03_h" "$r/two_filaments_l03_h.toml" \
    --ladder 256x64,384x96,512x128 --subset 2
  # the contact law on 8 pairs that come within its range, and its strength on one of them
  refined two_in_contact "$r/two_filaments_in_contact" "$r/two_filaments_in_contact.toml" \
    --refine contact_gap=1,0.5,0.25 --refine contact_strength=3e5,1e6,3e6 --subset 8
  campaign two_in_range "$r/two_filaments_in_range.toml"
  x cp runs/two_in_range/summary.parquet "$r/two_filaments_in_range.parquet"
  contact_in_range "$r/contact_in_range.md"
  campaign contact_strength "$r/contact_strength.toml"
  x cp runs/contact_strength/summary.parquet "$r/contact_strength.parquet"
  x python3 scripts/contact_strength_table.py "$r/contact_strength.parquet" \
    --md "$r/contact_strength.md"
  # the orbit map: the grid (dt ∝ h), N, the bend cutoff and dt on the 6 cases that can fail,
  # and its softest corner under the grid-free method
  refined orbit_map_budget "$r/orbit_map_budget" sweeps/orbit_classes.toml \
    --ladder 384x96,512x128,768x192 --refine N=51,76,101 --refine bend_filter=8,4,2 \
    --refine dt=5e-4,2.5e-4,1.25e-4 --from results/campaigns/orbit_classes.parquet --subset 6
  columns "$r" orbit_corner_stokeslet \
    bend_filter,N,orbit_class,min_beta_deg,tumbling_half_turns,t_sb,max_length_error_pct
  # the membrane (stop 50): the grid (dt ∝ h), dt, N and the spacing cutoff on the 6 cases
  # `--from` picks, the cutoff down to off, the membrane without the filter on the grid and N,
  # the averaging window t_end, and the filter under both methods
  refined membrane_budget "$r/membrane_budget" sweeps/membrane.toml \
    --ladder 128x32,256x64,512x128 --refine dt=1e-3,5e-4,2.5e-4 --refine N=51,76,101 \
    --refine spacing_filter=8,4,2 --from results/campaigns/membrane.parquet --subset 6
  refined membrane_cutoff "$r/membrane_cutoff" sweeps/membrane.toml \
    --refine spacing_filter=6,3,1,0 --from results/campaigns/membrane.parquet --subset 6
  refined membrane_nofilter "$r/membrane_no_filter" sweeps/membrane.toml --set spacing_filter=0 \
    --ladder 128x32,256x64,512x128 --refine N=51,76,101 \
    --from results/campaigns/membrane.parquet --subset 6
  refined membrane_tend "$r/membrane_t_end" sweeps/membrane.toml --refine t_end=4,8,16 \
    --from results/campaigns/membrane.parquet --subset 6
  columns "$r" membrane_methods \
    Hy,Kb,spacing_filter,scheme,flow_rate_ratio,q_top,q_bottom,max_length_error_pct
  x python3 scripts/membrane_ripple.py "$B" --md "$r/membrane_ripple.md"
  columns "$r" membrane_ks \
    Ks,spacing_filter,flow_rate_ratio,max_length_error_pct,length_change_pct,filter_energy_fraction
  campaign membrane_no_filter_all sweeps/membrane.toml --set spacing_filter=0
  x cp runs/membrane_no_filter_all/summary.parquet "$r/membrane_no_filter.parquet"
  x python3 scripts/every_knob_table.py membrane results/campaigns/membrane.parquet \
    "$r/membrane_no_filter.parquet" --labels "spacing filter 4σ,no filter" \
    --md "$r/membrane_no_filter.md"
  x python3 scripts/every_knob_table.py two results/campaigns/two_filaments_n26.parquet \
    results/campaigns/two_filaments.parquet --md "$r/two_filaments.md"
  x python3 scripts/every_knob_table.py two results/campaigns/two_filaments_no_bend_filter.parquet \
    results/campaigns/two_filaments.parquet --labels "no bend filter,bend filter" \
    --md "$r/bend_filter.md"
  x python3 scripts/every_knob_table.py orbit results/campaigns/orbit_classes_256.parquet \
    results/campaigns/orbit_classes.parquet --md "$r/orbit_map.md"
  x python3 scripts/every_knob_table.py orbit results/campaigns/orbit_classes_no_bend_filter.parquet \
    results/campaigns/orbit_classes.parquet --labels "no bend filter,bend filter" \
    --md "$r/orbit_bend.md"
  # the table only; the text of link_turns.md around it is by hand
  x python3 scripts/link_turns.py "$B" --md runs/link_turns_tables.md
}

all=(campaigns thesis convergence speed surrogates figures verification stokeslet thickness
  filter inextensible ends every_knob)
case $topic in
  all) for t in "${all[@]}"; do "$t"; done ;;
  campaigns | thesis | convergence | speed | surrogates | figures | verification | stokeslet \
    | thickness | filter | inextensible | ends | every_knob) "$topic" ;;
  *) echo "unknown topic '$topic'; one of: ${all[*]} all" >&2; exit 2 ;;
esac
