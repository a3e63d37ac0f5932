#!/usr/bin/env bash
# Test of `ibsweep slurm` on a real single-node SLURM (owned by the SLURM work, issue 8).
#
# Installs Debian's slurm-wlm and munge, writes a private single-node slurm.conf
# (proctrack/linuxproc, task/none, no accounting; own ports, munge socket and state folders
# under a temporary directory), and starts munged, slurmctld and slurmd as root. Then:
#  1. a tiny 4-case sweep as a 2-task array (%1) whose task 1 is cancelled before it starts:
#     the aggregation job (afterany) still runs, merges shard 0's 2 cases, exits 4 and names
#     shard 1; resubmitting that task and the merge job completes the campaign;
#  2. sweeps/quick.toml as a 2-task job array plus the aggregation job with
#     `ibsweep slurm ... --submit`; waits (bounded), and checks with pyarrow that the merged
#     summary equals a local `ibsweep run` of the same sweep case for case (every column but
#     timing and provenance);
#  3. quick.toml as one task, cancelled (SIGTERM, as at a time limit) once a checkpoint
#     exists: the task stops through its checkpoints; resubmitted, it resumes, and the merged
#     summary again equals the local run.
# The daemons it started are stopped by pid at exit (jobs still queued are cancelled first),
# whatever happened.
#
# Runs only as root with CI set (it installs system packages and starts daemons); elsewhere
# it prints why it skipped and exits 0. Environment: SLURM_TEST_TIMEOUT (seconds to wait for
# the jobs, default 900), SLURM_TEST_KEEP=1 keeps the temporary directory.
set -euo pipefail

skip() {
  echo "test_slurm: SKIPPED: $*"
  exit 0
}
[ "$(id -u)" = 0 ] || skip "not root (installs slurm-wlm and munge and starts their daemons)"
[ -n "${CI:-}" ] || skip "CI is not set (this test changes the machine; run as root with CI=1)"
command -v apt-get >/dev/null || skip "no apt-get (needs Debian's slurm-wlm and munge packages)"

ROOT=$(cd "$(dirname "$0")/.." && pwd)
TIMEOUT=${SLURM_TEST_TIMEOUT:-900}
T0=$(date +%s)
phase_t=$T0
phase() { # phase NAME: print how long the previous phase took
  local now
  now=$(date +%s)
  echo "test_slurm: [$((now - phase_t)) s] $1"
  phase_t=$now
}

W=$(mktemp -d /tmp/ibsweep-slurm-test.XXXXXX)
MUNGED_PID="" SLURMCTLD_PID="" SLURMD_PID="" JOB_IDS="" CREATED_POLICY=""
export SLURM_CONF="$W/etc/slurm.conf"

stop_pid() { # stop_pid NAME PID: TERM, up to 15 s, then KILL
  local name=$1 pid=$2 i
  [ -n "$pid" ] || return 0
  kill -0 "$pid" 2>/dev/null || { echo "test_slurm: $name (pid $pid) had already exited"; return 0; }
  kill -TERM "$pid" 2>/dev/null || true
  for i in $(seq 1 30); do
    kill -0 "$pid" 2>/dev/null || break
    sleep 0.5
  done
  if kill -0 "$pid" 2>/dev/null; then
    echo "test_slurm: $name (pid $pid) ignored SIGTERM; SIGKILL"
    kill -KILL "$pid" 2>/dev/null || true
  fi
  wait "$pid" 2>/dev/null || true
  echo "test_slurm: stopped $name (pid $pid)"
}

cleanup() {
  local rc=$?
  set +e
  if [ -n "$JOB_IDS" ] && [ -n "$SLURMCTLD_PID" ] && kill -0 "$SLURMCTLD_PID" 2>/dev/null; then
    # jobs of ours still queued or running (a failed or timed-out test): cancel them first so
    # no job step outlives the daemons
    if [ -n "$(squeue -h -j "$JOB_IDS" -o %i 2>/dev/null)" ]; then
      echo "test_slurm: cancelling jobs $JOB_IDS"
      scancel ${JOB_IDS//,/ } 2>/dev/null
      for _ in $(seq 1 20); do
        [ -z "$(squeue -h -j "$JOB_IDS" -o %i 2>/dev/null)" ] && break
        sleep 0.5
      done
    fi
  fi
  stop_pid slurmd "$SLURMD_PID"
  stop_pid slurmctld "$SLURMCTLD_PID"
  stop_pid munged "$MUNGED_PID"
  [ -n "$CREATED_POLICY" ] && rm -f /usr/sbin/policy-rc.d
  if [ "$rc" != 0 ]; then
    for f in "$W"/log/*.log "$W"/runs/*/slurm/*.out; do
      [ -f "$f" ] || continue
      echo "---- $f (last 30 lines)"
      tail -n 30 "$f"
    done
    echo "test_slurm: FAILED (exit $rc) after $(($(date +%s) - T0)) s; files kept in $W"
  elif [ -n "${SLURM_TEST_KEEP:-}" ]; then
    echo "test_slurm: files kept in $W"
  else
    rm -rf "$W"
  fi
  exit "$rc"
}
trap cleanup EXIT

# ---- packages ---------------------------------------------------------------------------
if command -v slurmctld >/dev/null && command -v slurmd >/dev/null && command -v sbatch >/dev/null &&
  command -v munged >/dev/null; then
  echo "test_slurm: slurm-wlm and munge already installed"
else
  # no service may start during the install (we start our own daemons below)
  if [ ! -e /usr/sbin/policy-rc.d ]; then
    printf '#!/bin/sh\nexit 101\n' >/usr/sbin/policy-rc.d
    chmod 755 /usr/sbin/policy-rc.d
    CREATED_POLICY=1
  fi
  apt-get update -q >"$W/apt.log" 2>&1 || { cat "$W/apt.log"; exit 1; }
  DEBIAN_FRONTEND=noninteractive apt-get install -y -q slurm-wlm munge >>"$W/apt.log" 2>&1 ||
    { tail -n 40 "$W/apt.log"; exit 1; }
  if [ -n "$CREATED_POLICY" ]; then rm -f /usr/sbin/policy-rc.d; CREATED_POLICY=""; fi
fi
echo "test_slurm: $(slurmctld -V), $(munged --version 2>&1 | head -n1)"
if ! python3 -c "import pyarrow" 2>/dev/null; then
  python3 -m pip install --quiet pyarrow 2>/dev/null ||
    python3 -m pip install --quiet --break-system-packages pyarrow
fi
phase "packages ready"

# ---- ibsweep ----------------------------------------------------------------------------
# The test profile's binary (the one `cargo test` just built, dependencies at opt-level 3): a
# release build here would compile polars a second time and double the CI build.
(cd "$ROOT" && cargo build --quiet)
IBSWEEP="${CARGO_TARGET_DIR:-$ROOT/target}/debug/ibsweep"
phase "ibsweep built"

# ---- munge and slurm --------------------------------------------------------------------
mkdir -p "$W/etc" "$W/munge" "$W/state" "$W/spool" "$W/log" "$W/runs"
chmod 755 "$W/munge"
dd if=/dev/urandom of="$W/munge/munge.key" bs=1024 count=1 status=none
chmod 400 "$W/munge/munge.key"
MUNGE_SOCKET="$W/munge/munge.socket.2"
munged --foreground --force --key-file="$W/munge/munge.key" --socket="$MUNGE_SOCKET" \
  --pid-file="$W/munge/munged.pid" --log-file="$W/log/munged.log" \
  --seed-file="$W/munge/munged.seed" >"$W/log/munged.stderr.log" 2>&1 &
MUNGED_PID=$!
for _ in $(seq 1 20); do [ -S "$MUNGE_SOCKET" ] && break; sleep 0.25; done
munge --socket="$MUNGE_SOCKET" -n | unmunge --socket="$MUNGE_SOCKET" >/dev/null ||
  { echo "test_slurm: munge does not work"; exit 1; }

NODE_LINE=$(slurmd -C | head -n1) # NodeName=… CPUs=… RealMemory=… as slurmd sees this machine
NODE=$(sed -n 's/^NodeName=\([^ ]*\).*/\1/p' <<<"$NODE_LINE")
CPUS=$(sed -n 's/.* CPUs=\([0-9]*\).*/\1/p' <<<"$NODE_LINE")
cat >"$SLURM_CONF" <<EOF
# single-node SLURM for scripts/test_slurm.sh
ClusterName=ibsweeptest
SlurmctldHost=$NODE(127.0.0.1)
SlurmctldPort=${SLURM_TEST_CTLD_PORT:-16817}
SlurmdPort=${SLURM_TEST_SLURMD_PORT:-16818}
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
AuthInfo=socket=$MUNGE_SOCKET
CredType=cred/munge
StateSaveLocation=$W/state
SlurmdSpoolDir=$W/spool
SlurmctldPidFile=$W/state/slurmctld.pid
SlurmdPidFile=$W/spool/slurmd.pid
SlurmctldLogFile=$W/log/slurmctld.log
SlurmdLogFile=$W/log/slurmd.log
SlurmctldDebug=info
SlurmdDebug=info
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
MpiDefault=none
SwitchType=switch/none
SchedulerType=sched/backfill
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
AccountingStorageType=accounting_storage/none
JobAcctGatherType=jobacct_gather/none
JobCompType=jobcomp/none
SlurmdParameters=config_overrides
ReturnToService=2
MailProg=/bin/true
KillWait=5
MinJobAge=600
$NODE_LINE NodeAddr=127.0.0.1 State=UNKNOWN
PartitionName=test Nodes=$NODE Default=YES MaxTime=INFINITE State=UP
EOF
slurmctld -D -c -f "$SLURM_CONF" >"$W/log/slurmctld.stderr.log" 2>&1 &
SLURMCTLD_PID=$!
slurmd -D -f "$SLURM_CONF" >"$W/log/slurmd.stderr.log" 2>&1 &
SLURMD_PID=$!
echo "test_slurm: munged pid $MUNGED_PID, slurmctld pid $SLURMCTLD_PID, slurmd pid $SLURMD_PID; node $NODE with $CPUS CPUs"
state=""
for _ in $(seq 1 120); do
  state=$(sinfo -h -n "$NODE" -o %t 2>/dev/null || true)
  [ "$state" = idle ] && break
  sleep 0.5
done
[ "$state" = idle ] || { echo "test_slurm: node $NODE not idle after 60 s (state '$state')"; exit 1; }
phase "SLURM up (node $NODE idle)"

# ---- helpers ---------------------------------------------------------------------------
wait_jobs() { # wait_jobs IDS DIR: until no job of IDS is queued or running (bounded)
  local ids=$1 dir=$2 deadline last="" now
  deadline=$(($(date +%s) + TIMEOUT))
  while [ -n "$(squeue -h -j "$ids" -o %i 2>/dev/null)" ]; do
    [ "$(date +%s)" -lt "$deadline" ] ||
      { squeue -j "$ids"; echo "test_slurm: jobs $ids not done after $TIMEOUT s"; exit 1; }
    now=$(squeue -h -j "$ids" -o '%i:%T' | tr '\n' ' ')
    if [ "$now" != "$last" ]; then
      echo "test_slurm: queue: $now"
      "$IBSWEEP" status "$dir" 2>/dev/null | sed 's/^/    /' || true
      last=$now
    fi
    sleep 1
  done
}
job_state() { scontrol -o show job "$1" | sed -n 's/.* JobState=\([A-Z_]*\) .*/\1/p' | sort -u | tr '\n' ' '; }
task_states() { # one line per array task
  scontrol -o show job "$1" | sed -n 's/^JobId=\([0-9]*\) ArrayJobId=\([0-9]*\) ArrayTaskId=\([0-9]*\) .* JobState=\([A-Z_]*\) .* ExitCode=\([0-9:]*\) .*/test_slurm:   array task \2_\3 (job \1): \4, exit \5/p'
}
submit() { # submit OUT ARGS...: ibsweep slurm --submit; sets ARRAY_ID and MERGE_ID
  local out=$1
  shift
  "$IBSWEEP" slurm "$@" --out "$out" --submit >"$W/submit.txt"
  cat "$W/submit.txt"
  ARRAY_ID=$(sed -n 's/^array_job_id=//p' "$W/submit.txt")
  MERGE_ID=$(sed -n 's/^merge_job_id=//p' "$W/submit.txt")
  [ -n "$ARRAY_ID" ] && [ -n "$MERGE_ID" ] || { echo "test_slurm: no job ids printed"; exit 1; }
  JOB_IDS="${JOB_IDS:+$JOB_IDS,}$ARRAY_ID,$MERGE_ID"
  scontrol -o show job "$MERGE_ID" | grep -q "Dependency=afterany:${ARRAY_ID}" ||
    { scontrol -o show job "$MERGE_ID"; echo "test_slurm: merge job lacks afterany:$ARRAY_ID"; exit 1; }
}

# ---- a task that never runs: the merge job still runs, names the shard; resubmit it ---------
TINY="$W/tiny.toml"
cat >"$TINY" <<'TOML'
scene = "two_filaments_shear"
[params]
nx = 64
ny = 16
N = 10
kernel = "peskin"
kernel_sigma = 0.0
spacing_filter = 8.0
scheme = "implicit_cn"
dt = 2.0e-4
t_end = 0.4
[axes]
Kb = [0.1, 1.0, 10.0, 100.0]
TOML
TOUT="$W/runs/tiny"
submit "$TOUT" "$TINY" --shards 2 --max-parallel 1 --partition test
scancel "${ARRAY_ID}_1" # task 1 waits behind %1: cancel it before it starts
wait_jobs "$ARRAY_ID,$MERGE_ID" "$TOUT"
task_states "$ARRAY_ID"
echo "test_slurm: merge job $MERGE_ID: $(job_state "$MERGE_ID")"
cat "$TOUT/slurm/merge.job-$MERGE_ID.out"
grep -q "^merged 2 of 4 cases" "$TOUT/slurm/merge.job-$MERGE_ID.out" &&
  grep -q "sbatch --array=1 " "$TOUT/slurm/merge.job-$MERGE_ID.out" ||
  { echo "test_slurm: the merge after a cancelled task should merge 2 of 4 and name shard 1"; exit 1; }
[ "$(job_state "$MERGE_ID")" = "FAILED " ] ||
  { echo "test_slurm: the merge of an incomplete campaign should exit 4 (FAILED)"; exit 1; }
python3 -c "import pyarrow.parquet as pq, sys; n = pq.read_table(sys.argv[1]).num_rows; sys.exit(n != 2)" \
  "$TOUT/summary.parquet" || { echo "test_slurm: summary should hold the 2 cases of shard 0"; exit 1; }
# resubmit the missing shard and merge again, as the merge log says
RE_ID=$(sbatch --parsable --array=1 "$TOUT/slurm/array.sbatch")
RE_ID=${RE_ID%%;*}
REMERGE_ID=$(sbatch --parsable --dependency=afterany:"$RE_ID" "$TOUT/slurm/merge.sbatch")
REMERGE_ID=${REMERGE_ID%%;*}
JOB_IDS="$JOB_IDS,$RE_ID,$REMERGE_ID"
wait_jobs "$RE_ID,$REMERGE_ID" "$TOUT"
echo "test_slurm: resubmitted shard 1 (job $RE_ID): $(job_state "$RE_ID"), merge $REMERGE_ID: $(job_state "$REMERGE_ID")"
grep -q "^merged 4 of 4 cases" "$TOUT/slurm/merge.job-$REMERGE_ID.out" &&
  [ "$(job_state "$REMERGE_ID")" = "COMPLETED " ] ||
  { cat "$TOUT/slurm/merge.job-$REMERGE_ID.out"; echo "test_slurm: the merge after resubmission should be complete"; exit 1; }
phase "cancelled task, incomplete merge, resubmission, complete merge"

# ---- the campaign through SLURM ---------------------------------------------------------
OUT="$W/runs/quick on slurm" # a space in the path: the scripts must quote it
submit "$OUT" "$ROOT/sweeps/quick.toml" --shards 2 --cpus-per-task 1 --max-parallel 2 \
  --time 00:20:00 --partition test
grep -q -- "--array=0-1%2" "$OUT/slurm/array.sbatch"
wait_jobs "$ARRAY_ID,$MERGE_ID" "$OUT"
phase "SLURM jobs of quick.toml ended"
task_states "$ARRAY_ID"
merge_state=$(job_state "$MERGE_ID")
echo "test_slurm: merge job $MERGE_ID: $merge_state"
echo "---- merge job log"
cat "$OUT/slurm/merge.job-$MERGE_ID.out"
[ "$merge_state" = "COMPLETED " ] || { echo "test_slurm: merge job ended $merge_state"; exit 1; }
for i in 0 1; do # each task ran its own shard: 3 cases, all computed by it
  log="$OUT/slurm/shard-$i.job-${ARRAY_ID}_$i.out"
  grep -q "shard $i/2" "$log" && grep -q "^3 cases: 0 already done, 3 finished now" "$log" ||
    { echo "test_slurm: shard $i log does not show 3 cases finished by shard $i/2:"; cat "$log"; exit 1; }
done
echo "test_slurm: each task computed the 3 cases of its shard"
"$IBSWEEP" status "$OUT"

# ---- an interrupted task (SIGTERM from scancel, as at a time limit) resumes on resubmission
IOUT="$W/runs/quick interrupted"
# checkpoint every second (inherited by the job) so the cancel lands mid-case on a fast machine
export IBSWEEP_CHECKPOINT_SECONDS=1
submit "$IOUT" "$ROOT/sweeps/quick.toml" --shards 1 --cpus-per-task "$CPUS" --partition test
deadline=$(($(date +%s) + TIMEOUT))
until [ -n "$(find "$IOUT/cases" -path '*/checkpoints/*' -type f 2>/dev/null | head -n1)" ]; do
  [ "$(date +%s)" -lt "$deadline" ] || { echo "test_slurm: no checkpoint after $TIMEOUT s"; exit 1; }
  sleep 1
done
unset IBSWEEP_CHECKPOINT_SECONDS
sleep 1
echo "test_slurm: a checkpoint exists; scancel $ARRAY_ID"
scancel "$ARRAY_ID"
wait_jobs "$ARRAY_ID,$MERGE_ID" "$IOUT"
task_states "$ARRAY_ID"
ilog="$IOUT/slurm/shard-0.job-${ARRAY_ID}_0.out"
tail -n 4 "$ilog"
grep -q "^interrupted; resume with the same command" "$ilog" ||
  { echo "test_slurm: the cancelled task did not stop through its checkpoint path"; exit 1; }
echo "test_slurm: merge job $MERGE_ID after the cancelled task: $(job_state "$MERGE_ID")"
head -n 1 "$IOUT/slurm/merge.job-$MERGE_ID.out"
"$IBSWEEP" status "$IOUT" | sed 's/^/    /'
RE_ID=$(sbatch --parsable "$IOUT/slurm/array.sbatch")
RE_ID=${RE_ID%%;*}
REMERGE_ID=$(sbatch --parsable --dependency=afterany:"$RE_ID" "$IOUT/slurm/merge.sbatch")
REMERGE_ID=${REMERGE_ID%%;*}
JOB_IDS="$JOB_IDS,$RE_ID,$REMERGE_ID"
wait_jobs "$RE_ID,$REMERGE_ID" "$IOUT"
tail -n 2 "$IOUT/slurm/shard-0.job-${RE_ID}_0.out"
[ "$(job_state "$REMERGE_ID")" = "COMPLETED " ] ||
  { cat "$IOUT/slurm/merge.job-$REMERGE_ID.out"; echo "test_slurm: merge after resubmission not complete"; exit 1; }
phase "interrupted task, resubmitted, merged"

# ---- the same sweep locally, and the comparisons ----------------------------------------
"$IBSWEEP" run "$ROOT/sweeps/quick.toml" --out "$W/runs/local" --jobs "$CPUS" 2>&1 | tail -n 2
phase "local run done"
cat >"$W/compare.py" <<'PY'
import math
import sys

import pyarrow.parquet as pq

VOLATILE = {"wall_seconds", "cell_steps_per_second", "resumed_from_step", "checkpoints_written",
            "checkpoint_seconds", "finished_unix", "host", "git_commit"}
slurm, local = (pq.read_table(p) for p in sys.argv[1:3])
problems = []
if set(slurm.column_names) != set(local.column_names):
    problems.append(f"columns differ: only slurm {set(slurm.column_names) - set(local.column_names)}, "
                    f"only local {set(local.column_names) - set(slurm.column_names)}")
rows = {name: {r["case_id"]: r for r in t.to_pylist()} for name, t in (("slurm", slurm), ("local", local))}
if set(rows["slurm"]) != set(rows["local"]):
    problems.append(f"case ids differ: slurm {sorted(rows['slurm'])}, local {sorted(rows['local'])}")
if len(rows["local"]) != 6:
    problems.append(f"expected 6 cases, the local run has {len(rows['local'])}")


def same(a, b):
    if isinstance(a, float) and isinstance(b, float) and math.isnan(a) and math.isnan(b):
        return True
    return a == b


compared = 0
for cid in sorted(set(rows["slurm"]) & set(rows["local"])):
    a, b = rows["slurm"][cid], rows["local"][cid]
    for col in sorted(set(a) & set(b) - VOLATILE):
        compared += 1
        if not same(a[col], b[col]):
            problems.append(f"case {cid} column {col}: slurm {a[col]!r} local {b[col]!r}")
for p in problems:
    print("test_slurm: MISMATCH", p)
if problems:
    sys.exit(1)
resumed = sum(1 for r in rows["slurm"].values() if (r.get("resumed_from_step") or 0) > 0)
if len(sys.argv) > 3 and sys.argv[3] == "--expect-resumed" and resumed == 0:
    print("test_slurm: MISMATCH no case of the interrupted campaign resumed from a checkpoint")
    sys.exit(1)
print(f"test_slurm: {sys.argv[1]} equals the local run: {len(rows['local'])} cases, "
      f"{compared} values compared ({len(slurm.column_names) - len(VOLATILE & set(slurm.column_names))} "
      f"columns, timing/provenance excluded); {resumed} cases resumed from a checkpoint")
PY
python3 "$W/compare.py" "$OUT/summary.parquet" "$W/runs/local/summary.parquet"
python3 "$W/compare.py" "$IOUT/summary.parquet" "$W/runs/local/summary.parquet" --expect-resumed
phase "compared"
echo "test_slurm: PASSED in $(($(date +%s) - T0)) s"
