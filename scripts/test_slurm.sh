#!/usr/bin/env bash
# Tests the Slurm recipes (scripts/slurm/) against a running Slurm, and the GNU parallel
# line of docs/cli.md. Run by scripts/test.sh (and so by .ci/run); needs root (it starts
# daemons) and a build (BUILD_DIR, default build).
#
# 1. Installs Debian's slurm-wlm, munge and parallel if missing; starts munged, slurmctld
#    and slurmd as one node on 127.0.0.1 (free ports) with a generated slurm.conf in a
#    temporary folder (proctrack/linuxproc, task/none: no cgroups). Fails, saying why,
#    if they do not come up.
# 2. Extraction over data/synthetic (a subset, small codebooks): one process (the
#    reference), then submit_extraction.sh --tasks 4 --wait (codebooks job -> 4-task
#    array -> merge job): features.h5 must be byte-identical.
# 3. Again into a new folder, 2 tasks, one frame per part; task 2 is cancelled (scancel)
#    after some of its parts and before the last, then requeued (scontrol requeue): it
#    must resume from its own parts, and the merge job's store must be byte-identical.
# 4. The trial array (submit_trials.sh: category protocol, 4 trials, one task each, then
#    kdes_train --merge-trials): metrics JSON and report identical to one kdes_train run
#    (all but the JSON's "seconds").
# 5. GNU parallel: parallel -j 2 kdes_extract ... --shard {}/4 ::: 1 2 3 4 (the shards
#    merge themselves; the merge lock lets one write): byte-identical store.
# Stops every daemon it started (by pid) whatever happens. Prints the times of each run
# and "slurm: identical" on success.
set -euo pipefail
cd "$(dirname "$0")/.."
src=$(pwd)
build=$(cd "${BUILD_DIR:-build}" 2>/dev/null && pwd) || build=""

fail() {
  echo "test_slurm: FAILED: $*" >&2
  exit 1
}
[ "$(id -u)" -eq 0 ] || fail "needs root (it starts munged, slurmctld and slurmd); run: sudo bash scripts/test_slurm.sh"
[ -n "$build" ] && [ -x "$build/apps/kdes_extract" ] && [ -x "$build/apps/kdes_train" ] ||
  fail "no kdes_extract/kdes_train in ${BUILD_DIR:-build}/apps (build first: bash scripts/build.sh)"
need=()
for t in sbatch scontrol sinfo slurmctld slurmd munged parallel; do command -v "$t" >/dev/null || need+=("$t"); done
if ((${#need[@]})); then
  echo "test_slurm: installing Slurm, munge and GNU parallel (missing: ${need[*]})"
  bash scripts/setup.sh slurm-wlm slurmctld slurmd slurm-client munge parallel >/dev/null ||
    fail "could not install slurm-wlm, munge and parallel"
fi
export PATH="$PATH:/usr/sbin:/sbin"

T=$(mktemp -d /tmp/kdes-test-slurm.XXXXXX)
chmod 755 "$T"  # munged insists that every folder above its socket is searchable by all
pids=()
ok=0
cleanup() {
  local rc=$?
  for ((k = ${#pids[@]} - 1; k >= 0; --k)); do kill "${pids[k]}" 2>/dev/null || true; done
  for p in "${pids[@]}"; do
    for _ in $(seq 50); do kill -0 "$p" 2>/dev/null || break; sleep 0.1; done
    kill -9 "$p" 2>/dev/null || true
    wait "$p" 2>/dev/null || true
  done
  if [ "$ok" != 1 ]; then
    for f in "$T"/log/*.log "$T"/munge/munged.log; do
      [ -f "$f" ] && { echo "--- last lines of $(basename "$f"):" >&2; tail -n 15 "$f" >&2; }
    done
    for f in "$T"/*/logs/*.out; do
      [ -f "$f" ] && { echo "--- $f:" >&2; tail -n 8 "$f" >&2; }
    done
  fi
  [ -n "${KDES_SLURM_KEEP_LOG:-}" ] && cp "$T/log/slurmctld.log" "$KDES_SLURM_KEEP_LOG" 2>/dev/null
  rm -rf "$T"
  exit "$rc"
}
trap cleanup EXIT
trap 'exit 130' INT TERM

# --- 1. munged, slurmctld, slurmd ---------------------------------------------------
mkdir -p "$T/munge" "$T/state" "$T/spool" "$T/log"
chmod 755 "$T/munge"
dd if=/dev/urandom of="$T/munge/munge.key" bs=1024 count=1 status=none
chmod 400 "$T/munge/munge.key"
munged -F --socket="$T/munge/munge.socket" --key-file="$T/munge/munge.key" --pid-file="$T/munge/munged.pid" \
  --log-file="$T/munge/munged.log" --seed-file="$T/munge/munged.seed" >"$T/log/munged.out" 2>&1 &
pids+=($!)
for _ in $(seq 100); do [ -S "$T/munge/munge.socket" ] && break; kill -0 "${pids[0]}" 2>/dev/null || break; sleep 0.1; done
[ -S "$T/munge/munge.socket" ] || fail "munged did not start: $(tail -n 3 "$T/log/munged.out" "$T/munge/munged.log" 2>/dev/null)"

free_port() {  # a port nothing listens on (bash's /dev/tcp connects when one does)
  local p
  while :; do
    p=$((20000 + RANDOM % 30000))
    (exec 3<>"/dev/tcp/127.0.0.1/$p") 2>/dev/null || { echo "$p"; return; }
  done
}
host=$(hostname -s)
ctld_port=$(free_port)
slurmd_port=$(free_port)
while [ "$slurmd_port" = "$ctld_port" ]; do slurmd_port=$(free_port); done
cat >"$T/slurm.conf" <<EOF
ClusterName=kdestest
SlurmctldHost=$host(127.0.0.1)
SlurmctldPort=$ctld_port
SlurmdPort=$slurmd_port
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$T/munge/munge.socket
SlurmUser=root
SlurmdUser=root
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
StateSaveLocation=$T/state
SlurmdSpoolDir=$T/spool
SlurmctldPidFile=$T/slurmctld.pid
SlurmdPidFile=$T/slurmd.pid
SlurmctldLogFile=$T/log/slurmctld.log
SlurmdLogFile=$T/log/slurmd.log
MailProg=/bin/true
SchedulerType=sched/backfill
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
ReturnToService=2
MpiDefault=none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
MinJobAge=600
NodeName=$host NodeAddr=127.0.0.1 CPUs=$(nproc) State=UNKNOWN
PartitionName=test Nodes=$host Default=YES MaxTime=INFINITE State=UP
EOF
export SLURM_CONF="$T/slurm.conf"
slurmctld -D -f "$SLURM_CONF" >"$T/log/slurmctld.out" 2>&1 &
pids+=($!)
slurmd -D -f "$SLURM_CONF" >"$T/log/slurmd.out" 2>&1 &
pids+=($!)
state=""
for _ in $(seq 150); do
  state=$(sinfo -h -o %T 2>/dev/null || true)
  [ "$state" = idle ] && break
  kill -0 "${pids[1]}" 2>/dev/null || fail "slurmctld exited: $(tail -n 5 "$T/log/slurmctld.out")"
  kill -0 "${pids[2]}" 2>/dev/null || fail "slurmd exited: $(tail -n 5 "$T/log/slurmd.out")"
  sleep 0.2
done
[ "$state" = idle ] || fail "the Slurm node did not become idle in 30 s (state \"$state\")"
echo "test_slurm: munged, slurmctld, slurmd up (one node, $(nproc) CPUs, ports $ctld_port/$slurmd_port)"

# --- helpers --------------------------------------------------------------------------
export KDES_BIN="$build/apps"
data="$src/data/synthetic"
echo '{"codebook":{"words":20,"max_frames":30}}' >"$T/config.json"
# 3 of the 6 categories (135 frames, 34 per shard), two descriptors, small codebooks.
args=(--category box,cylinder,mug --descriptors depth-gradient,size --config "$T/config.json")
now() { date +%s.%N; }
since() { awk -v a="$1" -v b="$(now)" 'BEGIN { printf "%.1f", b - a }'; }
same_file() { cmp -s "$1" "$2" || fail "$3: $2 differs from $1"; }
job_state() { scontrol -o show job "$1" 2>/dev/null | sed -n 's/.*JobState=\([A-Z_]*\).*/\1/p' | head -n 1; }
wait_state() {  # job, state, seconds
  local s=""
  for _ in $(seq $(($3 * 10))); do
    s=$(job_state "$1")
    [ "$s" = "$2" ] && return 0
    sleep 0.1
  done
  fail "job $1 is $s, not $2, after $3 s"
}

# --- 2. one process, then the extraction recipe with 4 array tasks ---------------------
t=$(now)
"$KDES_BIN/kdes_extract" "$data" -o "$T/single" "${args[@]}" --threads "$(nproc)" >/dev/null 2>"$T/single.log" ||
  fail "kdes_extract (one process) failed: $(tail -n 3 "$T/single.log")"
t_single=$(since "$t")
frames=$(grep -c . <<<"$(cd "$data" && ls box/*/*_depthcrop.png cylinder/*/*_depthcrop.png mug/*/*_depthcrop.png)")
echo "test_slurm: one process, $(nproc) threads: $frames frames in $t_single s"

t=$(now)
timeout 300 bash scripts/slurm/submit_extraction.sh --tasks 4 --wait "$data" "$T/slurm1" "${args[@]}" >"$T/submit1.log" 2>&1 ||
  fail "submit_extraction.sh --wait failed: $(tail -n 5 "$T/submit1.log")"
t_slurm=$(since "$t")
same_file "$T/single/features.h5" "$T/slurm1/features.h5" "Slurm array extraction"
[ "$(ls "$T"/slurm1/logs/shard-*.out | wc -l)" -eq 4 ] || fail "expected 4 shard logs"
echo "test_slurm: Slurm, codebooks + 4 array tasks + merge: identical store in $t_slurm s"

# --- 3. cancel one array task mid-run, requeue it ---------------------------------------
# 2 tasks here (67-68 frames each, one frame per part): task 2 runs long enough to be
# caught between its first and its last part.
mkdir -p "$T/slurm2"
cp "$T/slurm1/codebooks.h5" "$T/slurm2/"
bash scripts/slurm/submit_extraction.sh --tasks 2 --no-codebooks "$data" "$T/slurm2" "${args[@]}" --batch 1 \
  >"$T/submit2.log" 2>&1 || fail "submit_extraction.sh failed: $(cat "$T/submit2.log")"
arr=$(sed -n 's/^shards: job \([0-9]*\).*/\1/p' "$T/submit2.log")
merge=$(sed -n 's/^merge: job \([0-9]*\).*/\1/p' "$T/submit2.log")
[ -n "$arr" ] && [ -n "$merge" ] || fail "no job ids in: $(cat "$T/submit2.log")"
per_shard=$((frames / 2))  # shard 2 takes the odd positions
own_parts() {  # complete parts of shard 2 (first frame's position odd)
  local n=0 f p
  for f in "$T"/slurm2/parts/part-*.h5; do
    [ -e "$f" ] || continue
    p=${f##*/part-}
    p=$((10#${p%%-*}))
    [ $((p % 2)) -eq 1 ] && n=$((n + 1))
  done
  echo "$n"
}
for _ in $(seq 1200); do [ "$(own_parts)" -ge 1 ] && break; sleep 0.05; done
scancel "${arr}_2"
wait_state "${arr}_2" CANCELLED 30
done_before=$(own_parts)
[ "$done_before" -ge 1 ] && [ "$done_before" -lt "$per_shard" ] ||
  fail "task 2 was not cancelled mid-run ($done_before of $per_shard parts)"
# Its merge job can no longer run (afterok of a cancelled task): cancel it if Slurm has
# not, requeue the task, and submit the merge again, after the requeued task.
scancel "$merge" 2>/dev/null || true
scontrol requeue "${arr}_2" || fail "scontrol requeue ${arr}_2 failed"
# Slurm makes a requeued job wait (its begin time is set about two minutes ahead).
scontrol update JobId="${arr}_2" StartTime=now || fail "cannot start the requeued task now"
timeout 300 sbatch --parsable --wait --dependency="afterok:${arr}_2" -o "$T/slurm2/logs/merge-again-%j.out" \
  scripts/slurm/kdes_extract.sbatch merge "$data" "$T/slurm2" "${args[@]}" >/dev/null ||
  fail "the merge after the requeue failed: $(tail -n 5 "$T"/slurm2/logs/merge-again-*.out 2>&1)"
same_file "$T/single/features.h5" "$T/slurm2/features.h5" "Slurm array with a cancelled and requeued task"
log2="$T/slurm2/logs/shard-${arr}_2.out"
grep -q "restart 1" "$log2" || fail "task 2 did not run again after the requeue ($log2)"
resumed=$(sed -n 's/^resuming: \([0-9]*\) of.*/\1/p' "$log2" | tail -n 1)
[ -n "$resumed" ] && [ "$resumed" -ge "$done_before" ] ||
  fail "the requeued task 2 did not resume from its $done_before parts: $(grep -i resum "$log2" || true)"
echo "test_slurm: task 2 of 2 cancelled after $done_before of $per_shard frames, requeued, resumed from $resumed: identical store"

# --- 4. the trial array ------------------------------------------------------------------
targs=(--protocol category --trials 4 --combine)
t=$(now)
"$KDES_BIN/kdes_train" "$T/single" "${targs[@]}" --json "$T/single-metrics.json" --report "$T/single-report" \
  >"$T/train.log" 2>&1 || fail "kdes_train failed: $(tail -n 3 "$T/train.log")"
t_train=$(since "$t")
t=$(now)
timeout 300 bash scripts/slurm/submit_trials.sh --wait "$T/slurm1" "$T/trials" "${targs[@]}" >"$T/submit3.log" 2>&1 ||
  fail "submit_trials.sh --wait failed: $(tail -n 5 "$T/submit3.log")"
t_trials=$(since "$t")
[ "$(ls "$T"/trials/trials/trial-*.json | wc -l)" -eq 4 ] || fail "expected 4 trial files"
diff <(grep -v '^  "seconds":' "$T/single-metrics.json") <(grep -v '^  "seconds":' "$T/trials/metrics.json") >"$T/metrics.diff" ||
  fail "merged trial metrics differ from one run: $(head -n 20 "$T/metrics.diff")"
for f in "$T"/single-report/*; do same_file "$f" "$T/trials/report/$(basename "$f")" "merged trial report"; done
[ "$(ls "$T/trials/report" | wc -l)" -eq "$(ls "$T/single-report" | wc -l)" ] || fail "the merged report has other files"
echo "test_slurm: 4 trials as an array + merge: metrics and report identical to one run ($t_trials s; one run $t_train s)"

# --- 5. GNU parallel ---------------------------------------------------------------------
mkdir -p "$T/par"
cp "$T/slurm1/codebooks.h5" "$T/par/"
t=$(now)
parallel -j 2 "$KDES_BIN/kdes_extract" "$data" -o "$T/par" "${args[@]}" --threads 1 --shard {}/4 ::: 1 2 3 4 \
  >"$T/par.log" 2>&1 || fail "parallel kdes_extract failed: $(tail -n 5 "$T/par.log")"
t_par=$(since "$t")
same_file "$T/single/features.h5" "$T/par/features.h5" "GNU parallel, 4 shards"
echo "test_slurm: GNU parallel -j 2, 4 shards: identical store in $t_par s"

ok=1
echo "test_slurm: times (s): one process $t_single, Slurm 4 tasks $t_slurm (with codebooks), GNU parallel 4 shards $t_par (codebooks reused)"
echo "slurm: identical"
