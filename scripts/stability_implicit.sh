#!/usr/bin/env bash
# Stability of the implicit schemes at the thesis's grids and stiffest settings (issue 6):
# dt from 10× to 200× the explicit limit, 400 steps per point.
# Writes results/speed/stability_implicit/<scene>/{stability.parquet, *.png, boundary.txt}.
set -euo pipefail
bin=${1:-target/release/ibsweep}
# The two-filament and membrane runs pin the round-4 4-point line their committed results were made with (the scenes default to a fixed-width Gaussian since round 5).
run() { local scene=$1; shift; mkdir -p "results/speed/stability_implicit/$scene"; "$bin" stability "$scene" "$@" --scheme implicit,implicit_cn --steps 400 --out "results/speed/stability_implicit/$scene" | tee "results/speed/stability_implicit/$scene/boundary.txt"; }
run two_filaments_shear --set kernel=peskin --set kernel_sigma=0 --set spacing_filter=8 --dt 5e-5,1e-4,2e-4,5e-4,1e-3 --ks 5000,25000 --kb 1
run tethered_filament --dt 1e-4,2e-4,5e-4,1e-3,2e-3 --ks 5000,25000 --kb 1
run membrane --set kernel=peskin --set kernel_sigma=0 --dt 5e-5,1e-4,2e-4,5e-4,1e-3 --ks 25000 --kb 10
