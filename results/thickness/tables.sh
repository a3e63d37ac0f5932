#!/usr/bin/env bash
# The σ tables of results/thickness/README.md, from the committed campaign tables (issue 33
# item 7). Run from the repository root: bash results/thickness/tables.sh
set -euo pipefail
c=results/campaigns
s=results/stokeslet/orbit_sigma_channel.parquet
o=results/thickness
python3 scripts/sigma_table.py orbit \
  "stokeslet σ = 1/64::$s@kernel_sigma=0.015625" \
  "stokeslet σ = 1/128::$s@kernel_sigma=0.0078125" \
  "stokeslet σ = 1/256::$s@kernel_sigma=0.00390625" \
  "IB σ = 1/64 (128×32)::$c/orbit_classes_wide.parquet" \
  "IB σ = 1/128 (256×64)::$c/orbit_classes_256.parquet" \
  "IB σ = 1/256 (512×128)::$c/orbit_classes_narrow.parquet" > $o/orbit_map.md
python3 scripts/sigma_table.py two \
  "σ = 1/256 (512×128)::$c/two_filaments_narrow.parquet" \
  "σ = 1/128 (256×64)::$c/two_filaments_thin.parquet" \
  "σ = 1/64 (128×32)::$c/two_filaments_converged.parquet" > $o/two_filaments.md
python3 scripts/sigma_table.py membrane \
  "σ = 1/32 (256×64)::$c/membrane_sigma.parquet@kernel_sigma=0.03125" \
  "σ = 1/64 (512×128)::$c/membrane_sigma.parquet@kernel_sigma=0.015625" \
  "σ = 1/128 (1024×256)::$c/membrane_sigma.parquet@kernel_sigma=0.0078125" > $o/membrane.md
echo "wrote $o/orbit_map.md, $o/two_filaments.md, $o/membrane.md"
