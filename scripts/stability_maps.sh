#!/usr/bin/env bash
# Stability maps of the explicit scheme at the thesis's grids (issue 6): dt × Ks × Kb for
# tethered_filament, two_filaments_shear and membrane, 400 steps per point.
# Writes results/speed/stability/<scene>/{stability.parquet, *.png, boundary.txt}.
set -euo pipefail
bin=${1:-target/release/ibsweep}
# The two-filament and membrane runs pin the round-4 4-point line their committed results were made with (the scenes default to a fixed-width Gaussian since round 5).
run() { local scene=$1; shift; "$bin" stability "$scene" "$@" --steps 400 --out "results/speed/stability/$scene" | tee "results/speed/stability/$scene/boundary.txt"; }
mkdir -p results/speed/stability/{tethered_filament,two_filaments_shear,membrane}
run two_filaments_shear --set kernel=peskin --set kernel_sigma=0 --set spacing_filter=8 --dt 1.25e-6,2.5e-6,5e-6,1e-5,2e-5,4e-5 --ks 1000,5000,10000,25000 --kb 0.001,1
run tethered_filament --dt 2.5e-6,5e-6,1e-5,2e-5,4e-5,8e-5 --ks 1000,5000,10000,25000 --kb 0.01,1
run membrane --set kernel=peskin --set kernel_sigma=0 --dt 2.5e-6,5e-6,1e-5,2e-5,4e-5,8e-5 --ks 5000,25000 --kb 0.1,10
