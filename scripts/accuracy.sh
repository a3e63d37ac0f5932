#!/usr/bin/env bash
# Accuracy against cost (issue 6): grids × dt × schemes against a refined 1024×256 reference,
# for the three stiff scenes. Writes results/speed/accuracy/<scene>/{accuracy.parquet,png,md}.
# About 40 minutes on 2 cores.
set -euo pipefail
bin=${1:-target/release/ibsweep}
grids=128x32,256x64,512x128
# The two-filament and membrane runs pin the round-4 4-point line their committed results were made with (the scenes default to a fixed-width Gaussian since round 5).
run() { local scene=$1; shift; mkdir -p "results/speed/accuracy/$scene"; "$bin" accuracy "$scene" --grids $grids --scheme implicit,implicit_cn --thesis 512x128:1e-5:explicit --out "results/speed/accuracy/$scene" "$@" | tee "results/speed/accuracy/$scene/log.txt"; }
run tethered_filament --t-end 0.3 --samples 6 --dt 1e-4,2e-4,5e-4,1e-3 \
  --add 256x64:2e-5:explicit,128x32:5e-5:explicit --reference 1024x256:1e-4:implicit
run two_filaments_shear --set kernel=peskin --set kernel_sigma=0 --set spacing_filter=8 --t-end 0.5 --samples 5 --dt 1e-4,2e-4,5e-4 \
  --add 512x128:2e-5:explicit,256x64:2e-5:explicit,128x32:4e-5:explicit,256x64:2e-4:implicit_cn:noadv,512x128:2e-4:implicit_cn:noadv \
  --reference 1024x256:1e-4:implicit_cn
run membrane --set kernel=peskin --set kernel_sigma=0 --t-end 0.5 --samples 5 --dt 1e-4,2e-4,5e-4,1e-3 \
  --add 256x64:2e-5:explicit,128x32:5e-5:explicit --reference 1024x256:1e-4:implicit
