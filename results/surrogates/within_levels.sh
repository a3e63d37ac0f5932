#!/usr/bin/env bash
# Out-of-fold errors within each level of one input (default: Hy, column 3) from a
# `ibsweep fit --oof-out` CSV: RMSE, RMSE relative to the level's mean target, and R² within
# the level (n/a when the target does not vary there). Usage: within_levels.sh OOF.csv [COL]
set -euo pipefail
awk -F, -v col="${2:-3}" '
NR == 1 { for (i = 1; i <= NF; i++) h[i] = $i; tcol = col + 2; next }
{
  l = $col; n[l]++; s[l] += $tcol; ss[l] += $tcol * $tcol
  for (i = tcol + 1; i <= NF; i++) e[l, i] += ($i - $tcol) ^ 2
  last = NF
}
END {
  printf "| %s | model | mean target | RMSE | RMSE / mean | R² within level |\n|---|---|---|---|---|---|\n", h[col]
  for (l in n) {
    mean = s[l] / n[l]; sst = ss[l] - n[l] * mean * mean
    for (i = tcol + 1; i <= last; i++) {
      rmse = sqrt(e[l, i] / n[l])
      r2 = (sst > 1e-12 * n[l] * (mean * mean + 1)) ? sprintf("%.3f", 1 - e[l, i] / sst) : "n/a (constant)"
      name = h[i]; sub(/^.*_oof_?/, "", name); if (name == "") name = "mlp"
      printf "| %s | %s | %.4g | %.3g | %.2g | %s |\n", l, name, mean, rmse, rmse / mean, r2
    }
  }
}' "$1" | { read -r a; read -r b; echo "$a"; echo "$b"; sort -t'|' -k2,2n -s; }
