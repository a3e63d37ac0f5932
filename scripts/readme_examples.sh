#!/usr/bin/env bash
# Runs every command of the README's ```sh blocks as written, in order, in a scratch folder
# that links the repository's sweeps/ and results/, with `ibsweep` on PATH as the release
# binary (`cargo run --release --` is the same binary). `cargo test` lines are skipped: that
# is the test suite, which .ci/run runs. Exits non-zero at the first command that fails,
# naming it. Usage: scripts/readme_examples.sh [--list]
set -euo pipefail
repo=$(cd "$(dirname "$0")/.." && pwd)
commands=$(python3 - "$repo/README.md" <<'PY'
import sys
lines, block, cur = [], False, ""
for raw in open(sys.argv[1], encoding="utf-8"):
    line = raw.rstrip("\n")
    if line.strip().startswith("```"):
        block = line.strip() == "```sh" and not block
        continue
    if not block:
        continue
    cur += line[:-1] + " " if line.endswith("\\") else line
    if not line.endswith("\\"):
        if cur.strip():
            lines.append(cur.strip())
        cur = ""
print("\n".join(lines))
PY
)
if [ "${1:-}" = "--list" ]; then
  printf '%s\n' "$commands"
  exit 0
fi
bin=${IBSWEEP:-$repo/target/release/ibsweep}
[ -x "$bin" ] || (cd "$repo" && cargo build --release)
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
ln -s "$repo/sweeps" "$work/sweeps"
ln -s "$repo/results" "$work/results"
mkdir "$work/bin"
ln -s "$bin" "$work/bin/ibsweep"
export PATH="$work/bin:$PATH"
cd "$work"
n=0
total_start=$(date +%s)
while IFS= read -r cmd; do
  case "$cmd" in
    "cargo test"*) echo "skip (the test suite): $cmd"; continue ;;
    "cargo run --release -- "*) cmd="ibsweep ${cmd#cargo run --release -- }" ;;
  esac
  start=$(date +%s)
  if ! bash -c "$cmd" > "$work/last.log" 2>&1; then
    echo "FAILED: $cmd" >&2
    tail -20 "$work/last.log" >&2
    exit 1
  fi
  n=$((n + 1))
  echo "ok ($(( $(date +%s) - start )) s): $cmd"
done <<< "$commands"
echo "$n README commands ran as written in $(( $(date +%s) - total_start )) s"
