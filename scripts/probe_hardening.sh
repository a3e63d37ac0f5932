#!/usr/bin/env bash
# Outside probe of ibsweep's hardening (issue 36's categories), re-runnable on any build:
#   kill-and-resume (SIGKILL at random times, physics columns compared with an
#   uninterrupted run), signals (TERM/INT/HUP → exit 130 and a checkpoint), disk full (a
#   small tmpfs; root only), concurrent runners, damaged state (truncated or garbage files
#   in a finished folder), bad inputs, surrogate probes and security probes (ids as paths,
#   symlinks). Prints "category | tries | defects" and every defect found.
#
# Usage: scripts/probe_hardening.sh            (from the repository root)
# Sizes (defaults give a few minutes under nice -n 10 on 2 cores):
#   PROBE_KILLS=4 PROBE_DISK=3 PROBE_CONCURRENT=2 PROBE_SEED=1
#   IBSWEEP=target/debug/ibsweep (the binary probed)   PROBE_KEEP=1 keeps the scratch folder
# Needs: bash, python3 with pyarrow (table comparisons), mount/umount as root (disk full).
set -uo pipefail

BIN=${IBSWEEP:-target/debug/ibsweep}
BIN=$(readlink -f "$BIN")
KILLS=${PROBE_KILLS:-4}
DISK=${PROBE_DISK:-3}
CONC=${PROBE_CONCURRENT:-2}
RANDOM=${PROBE_SEED:-1}
WORK=$(mktemp -d /tmp/ibsweep-probe-XXXXXX)
NICE="nice -n 10"
export IBSWEEP_CHECKPOINT_SECONDS=0.5
[ -x "$BIN" ] || { echo "no binary $BIN (cargo build first, or set IBSWEEP)"; exit 2; }

declare -A TRIES DEFECTS
CATS=(kill_resume signals disk_full concurrent damaged_state bad_inputs surrogate security)
for c in "${CATS[@]}"; do TRIES[$c]=0; DEFECTS[$c]=0; done
NOTES=()
try() { TRIES[$1]=$((TRIES[$1] + 1)); }
defect() { DEFECTS[$1]=$((DEFECTS[$1] + 1)); NOTES+=("$1: $2"); }
cleanup() {
    mountpoint -q "$WORK/mnt" 2>/dev/null && umount "$WORK/mnt"
    [ -n "${PROBE_KEEP:-}" ] || rm -rf "$WORK"
}
trap cleanup EXIT

# A small campaign: 4 two-filament cases, ~1–3 s each on this machine.
SWEEP=$WORK/probe.toml
cat >"$SWEEP" <<'EOF'
scene = "two_filaments_shear"
description = "probe"
[params]
nx = 64
ny = 16
N = 10
kernel = "peskin"
kernel_sigma = 0.0
spacing_filter = 8.0
scheme = "implicit_cn"
dt = 2.0e-4
t_end = 0.2
sample_dt = 0.02
[axes]
L = [0.2, 0.3]
Kb = [0.01, 1.0]
EOF

# The signal trials need a run still going after a second, whatever the machine's speed.
SWEEP_LONG=$WORK/probe_long.toml
sed 's/^t_end = 0.2$/t_end = 4.0/' "$SWEEP" >"$SWEEP_LONG"

run() { $NICE "$BIN" run "$SWEEP" --out "$1" --jobs 2 --no-figures "${@:2}"; }
# In the background: `exec`, so that $! is ibsweep itself (nice execs it), which the kill
# and signal trials must reach, not a subshell.
run_bg() { exec $NICE "$BIN" run "$SWEEP" --out "$1" --jobs 2 --no-figures "${@:2}"; }

# Physics columns of two campaign summaries equal (timing and provenance left out).
same_physics() {
    python3 - "$1" "$2" <<'EOF'
import sys, pyarrow.parquet as pq
volatile = {"wall_seconds", "cell_steps_per_second", "resumed_from_step", "checkpoints_written",
            "checkpoint_seconds", "finished_unix", "host", "git_commit", "retries"}
try:
    a, b = (pq.read_table(p + "/summary.parquet").to_pydict() for p in sys.argv[1:3])
except Exception as e:
    print(f"unreadable summary: {e}"); sys.exit(1)
key = lambda t: sorted(range(len(t["case_id"])), key=lambda i: t["case_id"][i])
ia, ib = key(a), key(b)
if [a["case_id"][i] for i in ia] != [b["case_id"][i] for i in ib]:
    print("different cases"); sys.exit(1)
for c in a:
    if c in volatile: continue
    if c not in b: print(f"column {c} missing"); sys.exit(1)
    if [repr(a[c][i]) for i in ia] != [repr(b[c][i]) for i in ib]:
        print(f"column {c} differs"); sys.exit(1)
EOF
}

panicked() { grep -q "panicked" "$1"; }

echo "probing $BIN in $WORK"
REF=$WORK/ref
run "$REF" >"$WORK/ref.log" 2>&1 || { echo "reference run failed:"; tail "$WORK/ref.log"; exit 2; }
REF_SECONDS=$(python3 -c "
import pyarrow.parquet as pq; t = pq.read_table('$REF/summary.parquet').to_pydict()
print(max(2.0, sum(t['wall_seconds']) / 2))")

# ---- kill and resume --------------------------------------------------------------------
for i in $(seq 1 "$KILLS"); do
    try kill_resume
    d=$WORK/kill$i
    kills=$((1 + RANDOM % 2))
    for _ in $(seq 1 $kills); do
        run_bg "$d" >"$d.log" 2>&1 &
        pid=$!
        t=$(python3 -c "import random as r; r.seed($RANDOM); print(r.uniform(0.2, $REF_SECONDS))")
        sleep "$t"
        kill -KILL $pid 2>/dev/null
        wait $pid 2>/dev/null
    done
    if ! run "$d" >"$d.log" 2>&1; then
        defect kill_resume "trial $i: the resumed run failed ($(tail -1 "$d.log"))"
    elif ! why=$(same_physics "$REF" "$d"); then
        defect kill_resume "trial $i: $why after $kills SIGKILLs"
    fi
done

# ---- signals: exit 130 and a checkpoint --------------------------------------------------
for sig in TERM INT HUP; do
    try signals
    d=$WORK/sig$sig
    IBSWEEP_CHECKPOINT_SECONDS=1000 SWEEP=$SWEEP_LONG run_bg "$d" >"$d.log" 2>&1 &
    pid=$!
    sleep 1.0
    kill -$sig $pid
    wait $pid 2>/dev/null
    rc=$?
    n=$(find "$d/cases" -name 'ckpt-*.bin' 2>/dev/null | wc -l)
    done_n=$(find "$d/cases" -name done.json 2>/dev/null | wc -l)
    if [ $rc -ne 130 ]; then
        defect signals "SIG$sig: exit $rc, expected 130"
    elif [ "$n" -eq 0 ] && [ "$done_n" -lt 4 ]; then
        defect signals "SIG$sig: no checkpoint written on the stop"
    fi
done

# ---- disk full ---------------------------------------------------------------------------
mkdir -p "$WORK/mnt"
if [ "$(id -u)" -eq 0 ] && mount -t tmpfs -o size=64k tmpfs "$WORK/mnt" 2>/dev/null; then
    umount "$WORK/mnt"
    sizes=(48k 160k 400k 1m 2m)
    for i in $(seq 0 $((DISK - 1))); do
        size=${sizes[$((i % ${#sizes[@]}))]}
        try disk_full
        mount -t tmpfs -o size=$size tmpfs "$WORK/mnt"
        run "$WORK/mnt/c" >"$WORK/disk$i.log" 2>&1
        rc=$?
        log=$WORK/disk$i.log
        if panicked "$log" || [ $rc -eq 101 ] || [ $rc -gt 128 ]; then
            defect disk_full "tmpfs $size: crash (exit $rc)"
        elif [ $rc -ne 0 ] && ! grep -q "No space left on device" "$log"; then
            defect disk_full "tmpfs $size: exit $rc without 'No space left on device': \
$(grep -m1 -i error "$log")"
        elif grep -q "Invalid thrift" "$log"; then
            defect disk_full "tmpfs $size: 'Invalid thrift' reported"
        fi
        umount "$WORK/mnt"
    done
fi

# ---- concurrent runners ------------------------------------------------------------------
for i in $(seq 1 "$CONC"); do
    try concurrent
    d=$WORK/conc$i
    pids=()
    for r in 1 2 3; do
        [ $r -eq 3 ] && [ $((i % 2)) -eq 0 ] && continue
        run_bg "$d" >"$d.$r.log" 2>&1 &
        pids+=($!)
    done
    bad=0
    for p in "${pids[@]}"; do wait "$p"; rc=$?; [ $rc -eq 101 ] && bad=1; done
    for f in "$d".*.log; do panicked "$f" && bad=1; done
    run "$d" >"$d.final.log" 2>&1 || bad=2
    if [ $bad -eq 1 ]; then defect concurrent "trial $i: a runner crashed";
    elif [ $bad -eq 2 ]; then defect concurrent "trial $i: the final run failed";
    elif ! why=$(same_physics "$REF" "$d"); then defect concurrent "trial $i: $why"; fi
done

# ---- damaged state in a finished folder --------------------------------------------------
first_case() { ls "$1/cases" | head -1; }
damage() { # variant folder
    local c; c=$(first_case "$2")
    case $1 in
        trunc_summary) truncate -s 100 "$2/summary.parquet" ;;
        garbage_summary) head -c 3000 /dev/urandom >"$2/summary.parquet" ;;
        no_summary) rm -f "$2/summary.parquet" ;;
        trunc_case_summary) truncate -s 50 "$2/cases/$c/summary.parquet" ;;
        garbage_timeseries) head -c 999 /dev/urandom >"$2/cases/$c/timeseries.parquet" ;;
        no_timeseries) rm -f "$2/cases/$c/timeseries.parquet" ;;
        no_done) rm -f "$2/cases/$c/done.json" ;;
        garbage_done) echo '{"x":' >"$2/cases/$c/done.json" ;;
        garbage_case_json) echo 'nope' >"$2/cases/$c/case.json" ;;
        garbage_manifest) echo '[1,2' >"$2/manifest.json" ;;
        empty_manifest) : >"$2/manifest.json" ;;
        checkpoints_file) rm -rf "$2/cases/$c/checkpoints"; rm -f "$2/cases/$c/done.json";
            echo x >"$2/cases/$c/checkpoints" ;;
        no_done_no_timeseries) rm -f "$2/cases/$c/done.json"
            rm -f "$2/cases/$c/timeseries.parquet" ;;
        no_done_edited) rm -f "$2/cases/$c/done.json"
            python3 - "$2/cases/$c/summary.parquet" <<'PY'
import sys, pyarrow as pa, pyarrow.parquet as pq
t = pq.read_table(sys.argv[1]); c = "final_theta_deg" if "final_theta_deg" in t.column_names \
    else [n for n in t.column_names if n.startswith("f1_")][0]
i = t.column_names.index(c)
pq.write_table(t.set_column(i, c, pa.array([12345.0] * t.num_rows)), sys.argv[1])
PY
            ;;
    esac
}
for v in trunc_summary garbage_summary no_summary trunc_case_summary garbage_timeseries \
    no_timeseries no_done garbage_done garbage_case_json garbage_manifest empty_manifest \
    checkpoints_file no_done_no_timeseries no_done_edited; do
    try damaged_state
    d=$WORK/dmg_$v
    cp -r "$REF" "$d"
    damage $v "$d"
    $NICE "$BIN" status "$d" >"$d.status.log" 2>&1
    src=$?
    run "$d" >"$d.log" 2>&1
    rc=$?
    if panicked "$d.status.log" || [ $src -eq 101 ]; then
        defect damaged_state "$v: status crashed"
    elif panicked "$d.log" || [ $rc -eq 101 ]; then
        defect damaged_state "$v: run crashed"
    elif [ $rc -eq 0 ] && ! why=$(same_physics "$REF" "$d"); then
        defect damaged_state "$v: run exited 0 but $why"
    elif [ $rc -eq 0 ] && [[ $v == *no_timeseries ]] && \
        [ ! -f "$d/cases/$(first_case "$d")/timeseries.parquet" ]; then
        defect damaged_state "$v: run exited 0 without regenerating timeseries.parquet"
    elif [[ $v == *summary && $v != trunc_case_summary ]] && \
        ! grep -qi "summary" "$d.status.log"; then
        defect damaged_state "$v: status does not report the campaign summary's state"
    fi
done

# ---- bad inputs: a clean error (exit 2), never a panic -----------------------------------
bad() { # description, then the command's arguments
    local what=$1; shift
    try bad_inputs
    $NICE "$BIN" "$@" >"$WORK/bad.log" 2>&1
    local rc=$?
    if panicked "$WORK/bad.log" || [ $rc -ne 2 ]; then
        defect bad_inputs "$what: exit $rc $(grep -m1 -E 'panicked|error' "$WORK/bad.log")"
    fi
}
B=$WORK/bad
for set in Re=1e200 Re=0 Re=-1 angle=1e300 Kb=3e5 Kb=-1 Ks=1e7 Ks=nan t_end=1e300 t_end=0 \
    dt=1e-300 dt=-1 K=inf L=0 L=1e300 N=1 N=10000000000 nx=0 nx=1e30 frames=1000000000000 \
    sample_dt=0 cfl_max=-1 seed_c=1 kernel=nope scheme=nope Kb= Kb=abc; do
    bad "case --set $set" case two_filaments_shear --set "$set" --set scheme=stokes --out "$B"
done
for opt in "--jobs 0" "--jobs nan" "--checkpoint-seconds -1" "--max-retries 99" \
    "--audit 2" "--shard 3/2" "--max-memory 0" "--max-cases 1" "--progress-seconds -1"; do
    # shellcheck disable=SC2086
    bad "run $opt" run "$SWEEP" --out "$B" $opt
done
printf 'scene = "two_filaments_shear"\n[axes]\nKb = [1e300]\n' >"$WORK/b1.toml"
printf 'scene = "two_filaments_shear"\n[axes]\nL = [0.2, 0.2]\n' >"$WORK/b2.toml"
printf 'scene = "nope"\n' >"$WORK/b3.toml"
head -c 500 /dev/urandom >"$WORK/b4.toml"
for f in b1 b2 b3 b4; do bad "plan $f.toml" plan "$WORK/$f.toml"; done
bad "slurm --max-cases 1" slurm "$SWEEP" --out "$B" --shards 2 --max-cases 1
bad "predict without a model" predict --model "$WORK/none.json" --set L=1

# ---- surrogate probes --------------------------------------------------------------------
python3 - "$WORK" <<'EOF'
import sys, math, pyarrow as pa, pyarrow.parquet as pq
w = sys.argv[1]
L = [0.1 + 0.05 * i for i in range(5) for _ in range(5)]
Kb = [0.001 * 3 ** j for _ in range(5) for j in range(5)]
y = [l * 3 + math.log(k) * 0.1 for l, k in zip(L, Kb)]
pq.write_table(pa.table({"L": L, "Kb": Kb, "y": y}), f"{w}/train.parquet")
pq.write_table(pa.table({"L": [0.2, 5.0], "Kb": [0.01, 100.0]}), f"{w}/rows.parquet")
EOF
M=$WORK/m.json
$NICE "$BIN" fit --table "$WORK/train.parquet" --inputs L,Kb --log-inputs Kb --target y \
    --arch 3 --folds 3 --restarts 1 --no-baselines --out "$M" >"$WORK/fit.log" 2>&1 \
    || defect surrogate "fit failed: $(tail -1 "$WORK/fit.log")"
surrogate() { # what, expected exit, expected text, command...
    local what=$1 want=$2 text=$3; shift 3
    try surrogate
    $NICE "$BIN" "$@" >"$WORK/sur.log" 2>&1
    local rc=$?
    if panicked "$WORK/sur.log" || [ $rc -ne "$want" ] || ! grep -q -- "$text" "$WORK/sur.log"; then
        defect surrogate "$what: exit $rc, expected $want with '$text'"
    fi
}
edit_model() { python3 -c "
import json, sys; m = json.load(open('$M')); $1; json.dump(m, open('$2', 'w'))"; }
surrogate "predict --set inside" 0 "interval" predict --model "$M" --set L=0.2 --set Kb=0.01
IN=(--set L=0.2 --set Kb=0.01)
surrogate "predict --set outside warns" 0 "extrapolating" predict --model "$M" \
    --set L=5 --set Kb=100
surrogate "predict --table outside warns" 0 "extrapolating in 1 of 2" predict --model "$M" \
    --table "$WORK/rows.parquet" --out "$WORK/pred.parquet"
try surrogate
python3 -c "
import pyarrow.parquet as pq; t = pq.read_table('$WORK/pred.parquet').to_pydict()
assert t['extrapolated'] == [False, True], t.get('extrapolated')" 2>/dev/null \
    || defect surrogate "predict --table: no 'extrapolated' column [False, True]"
edit_model "m['interval']['quantile'][0] = -1" "$WORK/q.json"
surrogate "interval.quantile = -1" 2 "interval.quantile" predict --model "$WORK/q.json" "${IN[@]}"
edit_model "m['interval']['level'] = 2" "$WORK/l.json"
surrogate "interval.level = 2" 2 "interval.level" predict --model "$WORK/l.json" "${IN[@]}"
edit_model "m['input_scaling']['scale'][0] = 0" "$WORK/s.json"
surrogate "scale 0" 2 "scale" predict --model "$WORK/s.json" "${IN[@]}"
edit_model "m['layers'] = m['layers'][:1]" "$WORK/ly.json"
surrogate "a layer removed" 2 "layers" predict --model "$WORK/ly.json" "${IN[@]}"
surrogate "predict --set Kb=-1 (log input)" 2 "error" predict --model "$M" --set L=0.2 --set Kb=-1
surrogate "predict missing input" 2 "missing input" predict --model "$M" --set L=0.2
surrogate "predict unknown input" 2 "not an input" predict --model "$M" "${IN[@]}" --set Q=1
surrogate "fit --inputs L,L" 2 "given twice" fit --table "$WORK/train.parquet" --inputs L,L \
    --target y --out "$WORK/dup.json"
surrogate "fit unknown column" 2 "error" fit --table "$WORK/train.parquet" --inputs L,Q \
    --target y --out "$WORK/q2.json"
surrogate "fit --interval 1.5" 2 "error" fit --table "$WORK/train.parquet" --inputs L \
    --target y --interval 1.5 --out "$WORK/i.json"

# ---- security: ids as paths, symlinks ----------------------------------------------------
mkdir -p "$WORK/outside"
for bad_id in "../../outside" "$WORK/outside" "a/../../outside"; do
    try security
    d=$WORK/sec_$RANDOM
    cp -r "$REF" "$d"
    python3 -c "
import json; p = '$d/manifest.json'; m = json.load(open(p))
m['cases'][0]['case_id'] = '$bad_id'; json.dump(m, open(p, 'w'))"
    for cmd in status merge report; do
        case $cmd in
            report) $NICE "$BIN" report "$d" --out "$d/r.html" >/dev/null 2>&1 ;;
            *) $NICE "$BIN" $cmd "$d" >/dev/null 2>&1 ;;
        esac
    done
    if [ -n "$(ls -A "$WORK/outside")" ]; then
        defect security "case id '$bad_id': files created outside the folder: $(ls "$WORK/outside")"
        rm -rf "$WORK/outside"/*
    fi
done
try security
d=$WORK/sec_link
cp -r "$REF" "$d"
c=$(first_case "$d")
rm -f "$d/cases/$c/done.json"
mkdir -p "$WORK/victim"
echo keep >"$WORK/victim/precious"
ln -s "$WORK/victim" "$d/cases/$c/checkpoints"
run "$d" >"$d.log" 2>&1
if [ ! -f "$WORK/victim/precious" ] || panicked "$d.log"; then
    defect security "a checkpoints symlink made the run delete a file in its target (or crash)"
fi
try security
d=$WORK/sec_sweep
mkdir -p "$d"
printf 'scene = "two_filaments_shear"\nname = "x$(touch %s/pwned)"\n' "$WORK" >"$d/s.toml"
$NICE "$BIN" slurm "$d/s.toml" --out "$d/o" --shards 2 >/dev/null 2>&1
[ -e "$WORK/pwned" ] && defect security "a sweep name ran a shell command in slurm"
bash -n "$d/o/slurm/"*.sh 2>/dev/null || true

# ---- table -------------------------------------------------------------------------------
printf '\n%-15s | %5s | %7s\n' category tries defects
printf -- '----------------+-------+--------\n'
total=0
for c in "${CATS[@]}"; do
    printf '%-15s | %5d | %7d\n' "$c" "${TRIES[$c]}" "${DEFECTS[$c]}"
    total=$((total + DEFECTS[$c]))
done
if [ ${#NOTES[@]} -gt 0 ]; then
    printf '\ndefects:\n'
    printf '  %s\n' "${NOTES[@]}"
fi
[ "$(id -u)" -eq 0 ] || echo "(disk_full skipped: needs root for a tmpfs)"
exit $((total > 0 ? 1 : 0))
