#!/usr/bin/env bash
# plan (no local calibration) against measured wall time on an idle machine.
# Usage: scripts/plan_accuracy.sh [SWEEP.toml ...]   (default: quick, membrane, two_filaments)
# B=path/to/ibsweep picks the binary (default: the release build, as the README runs it).
cd "$(dirname "$0")/.."; mkdir -p "${OUT:-/tmp/plan_accuracy}"
B=${B:-./target/release/ibsweep}
SWEEPS=("$@")
[ ${#SWEEPS[@]} -gt 0 ] || SWEEPS=(sweeps/quick.toml sweeps/membrane.toml sweeps/two_filaments_n26.toml)
# Prints one Markdown row per sweep (results/speed/plan_accuracy.md).
for s in "${SWEEPS[@]}"; do
  n=$(basename $s .toml)
  t0=$(date +%s.%N)
  IBSWEEP_CALIBRATION=/none $B plan $s --format json 2>/dev/null > ${OUT:-/tmp/plan_accuracy}/plan_$n.json
  t1=$(date +%s.%N)
  rm -rf ${OUT:-/tmp/plan_accuracy}/run_$n
  /usr/bin/time -f "%e %U %S" -o ${OUT:-/tmp/plan_accuracy}/time_$n $B run $s --out ${OUT:-/tmp/plan_accuracy}/run_$n --jobs 2 --no-figures > /dev/null 2>&1
  python3 - "$n" "$t0" "$t1" <<'PY'
import json,os,sys
D=os.environ.get("OUT","/tmp/plan_accuracy")
n,t0,t1=sys.argv[1],float(sys.argv[2]),float(sys.argv[3])
d=json.load(open(f"{D}/plan_{n}.json"))
w,u,s=map(float,open(f"{D}/time_{n}").read().split())
e=d["wall_seconds_left_estimate"]
print(f"| {n} | {d['cases']} | {d['rate_source']} | {e:.1f} | {w:.1f} | {100*(e-w)/w:+.0f} % | {d['cpu_seconds_left_estimate']:.1f} | {u+s:.1f} | {t1-t0:.1f} s |")
PY
done
