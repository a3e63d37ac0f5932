#!/usr/bin/env bash
# Thesis Table 4.2: % length error of the tethered filament against the grid (Ks = 5000,
# Kb = 1, dt = 1e-5, t = 1), beside the thesis's numbers, plus ibsweep's own refinement at a
# fixed ds/h. Writes results/table_4_2.md.
#
# Usage: scripts/table_4_2.sh [path/to/ibsweep]
#   Part 1 is the thesis's recipe: explicit, N = 100 at every grid. 256×64 takes about 1.5 min,
#   512×128 about 10 min and 1024×256 about 40 min on one core. The 512×128 case is the
#   Ks = 5000 row of scripts/table_4_1.sh, reused if that script has run.
#   At 1024×256 the explicit step is unstable at dt = 1e-5 here, so part 2 repeats the three
#   grids with N = 100 and implicit elastic forces at dt = 1e-4 (about 15 min at 1024×256).
#   Part 3 refines grid and points together (ds ≈ 1.1 h, implicit, dt = 1e-3): minutes.
# A case whose summary.parquet exists is not run again.
set -euo pipefail
cd "$(dirname "$0")/.."
bin=${1:-target/release/ibsweep}
out=${OUT:-runs/table_4_2}
mkdir -p "$out" results

run() { # dir, then --set arguments
  local dir=$1; shift
  [[ -f $dir/summary.parquet ]] || "$bin" case tethered_filament "$@" --out "$dir" >/dev/null || true
}

thesis_dirs=()
for g in "256 64 5.26" "512 128 1.86" "1024 256 1.82"; do
  set -- $g
  dir="$out/${1}x$2"
  if [[ $1 == 512 && -f runs/table_4_1/Ks5000_dt1e-5_peskin/summary.parquet ]]; then
    dir=runs/table_4_1/Ks5000_dt1e-5_peskin
  fi
  run "$dir" --set scheme=explicit --set N=100 --set Ks=5000 --set dt=1e-5 --set nx="$1" --set ny="$2"
  thesis_dirs+=("$dir:$3")
done

# The thesis's N = 100 with implicit elastic forces at dt = 1e-4: the same points and grids,
# stable at 1024×256 where the explicit dt = 1e-5 is not.
imp_dirs=()
for g in "256 64" "512 128" "1024 256"; do
  set -- $g
  dir="$out/implicit_${1}x$2"
  run "$dir" --set scheme=implicit --set N=100 --set Ks=5000 --set dt=1e-4 --set nx="$1" --set ny="$2"
  imp_dirs+=("$dir:-")
done

own_dirs=()
# dt = 1e-3 passes the CFL bound at 1024×256 in the first steps, so that grid runs 5e-4.
for g in "128 32 13 1e-3" "256 64 26 1e-3" "512 128 51 1e-3" "1024 256 101 5e-4"; do
  set -- $g
  dir="$out/fixed_ds_${1}x$2"
  run "$dir" --set scheme=implicit --set dt="$4" --set N="$3" --set Ks=5000 --set nx="$1" --set ny="$2"
  own_dirs+=("$dir:-")
done

python3 - "$("$bin" --version | cut -d' ' -f2)" "${thesis_dirs[@]}" -- "${imp_dirs[@]}" -- "${own_dirs[@]}" <<'PY' > results/thesis/ch4/table_4_2.md
import math, sys
import pyarrow.parquet as pq

version, args = sys.argv[1], sys.argv[2:]
parts, cur = [], []
for a in args + ["--"]:
    if a == "--":
        parts.append(cur); cur = []
    else:
        cur.append(a)

def row(spec):
    d, thesis = spec.rsplit(":", 1)
    try:
        s = pq.read_table(f"{d}/summary.parquet").to_pylist()[0]
        ts = pq.read_table(f"{d}/timeseries.parquet").to_pydict()
    except Exception as e:  # a case that failed to start has no summary
        return None, f"| {d} | missing ({e}) |"
    eps = [abs(x) for x in ts["length_error"]]
    # time-weighted mean of |ε| over the run (samples are equally spaced)
    mean = 100 * sum(eps) / len(eps)
    status = s["status"] if s["status"] == "done" else f"{s['status']}: {s['failure']}"
    h = s["Lx"] / s["nx"]
    ds = s["L"] / (s["N"] - 1)
    errs = (f"{s['max_length_error_pct']:.3f} | {s['final_length_error_pct']:.3f} | {mean:.3f}"
            if s["status"] == "done" else "— | — | —")
    return s, (f"| {s['nx']}×{s['ny']} | {s['N']} | {ds / h:.2f} | {s['scheme']} | {s['dt']:g} | {thesis} | "
               f"{errs} | "
               f"{status} | {s['wall_seconds']:.0f} |")

head = ("| grid | N | ds/h | scheme | dt | thesis ε % | ibsweep max ε % | ε(t = 1) % | mean ε % | status | wall s |\n"
        "|---|---|---|---|---|---|---|---|---|---|---|")
print("# Thesis Table 4.2: tethered filament length error against the grid (Ks = 5000, Kb = 1, t = 1)\n")
print(f"Command: `scripts/table_4_2.sh` (ibsweep {version}). Peskin kernel, start from the developed flow.\n")
print("## 1. The thesis's recipe: explicit, dt = 1e-5, N = 100 at every grid\n")
print(head)
errs = []
for spec in parts[0]:
    s, line = row(spec)
    print(line)
    if s and s["status"] == "done":
        errs.append((s["Lx"] / s["nx"], s["max_length_error_pct"]))
titles = ["## 2. The thesis's points (N = 100) with implicit elastic forces, dt = 1e-4",
          "## 3. ibsweep's refinement: grid and points together (ds ≈ 1.1 h), implicit, dt = 1e-3 (5e-4 at 1024×256)"]
series = [("1", errs)]
for k, title in enumerate(titles, start=2):
    print(f"\n{title}\n")
    print(head)
    e = []
    for spec in parts[k - 1]:
        s, line = row(spec)
        print(line)
        if s and s["status"] == "done":
            e.append((s["Lx"] / s["nx"], s["max_length_error_pct"]))
    series.append((str(k), e))
for name, e in series:
    if len(e) >= 2:
        orders = [math.log(a[1] / b[1]) / math.log(a[0] / b[0]) for a, b in zip(e, e[1:])]
        print(f"\nObserved order of max ε between successive grids, part {name}: "
              + ", ".join(f"{p:.2f}" for p in orders))
PY
cat results/thesis/ch4/table_4_2.md
