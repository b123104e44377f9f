#!/usr/bin/env bash
# Submits a protocol's trials to Slurm as an array (one task per split, --requeue) and
# the merge of their metrics as a dependent job (--dependency=afterok), both running
# kdes_train_trials.sbatch (beside this script). Prints the job ids.
#
#   submit_trials.sh [--tasks N] [--wait] [--sbatch "OPTIONS"] FEATURES_DIR RESULTS_DIR
#                    --protocol P [kdes_train options...]
#
#   --tasks N           array tasks = the protocol's splits. Default: 1 for instance-lso,
#                       the --trials value (default 10) for instance-acf and category;
#                       category-subsampled needs it (trials x (categories - 1)).
#   --wait              wait for the merge job (sbatch --wait); exit with its status
#   --sbatch "OPTIONS"  extra sbatch options for every job (partition, time, memory, ...)
# Results: RESULTS_DIR/trials/trial-I.json, RESULTS_DIR/metrics.json, RESULTS_DIR/report/.
# Logs: RESULTS_DIR/logs/. kdes_train is taken from KDES_BIN when set, otherwise PATH.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
tasks=""
wait=0
extra=()
while [ $# -gt 0 ]; do
  case "$1" in
    --tasks) tasks=${2:?}; shift 2 ;;
    --wait) wait=1; shift ;;
    --sbatch) read -r -a extra <<<"${2:?}"; shift 2 ;;
    -h|--help) sed -n '2,16p' "$0"; exit 0 ;;
    --) shift; break ;;
    -*) echo "submit_trials.sh: unknown option $1 (see --help)" >&2; exit 1 ;;
    *) break ;;
  esac
done
if [ $# -lt 2 ]; then
  echo "usage: submit_trials.sh [--tasks N] [--wait] [--sbatch OPTS] FEATURES_DIR RESULTS_DIR --protocol P [kdes_train options...]" >&2
  exit 1
fi
features=$1 results=$2
shift 2
protocol="" trials=10
args=("$@")
for ((k = 0; k < ${#args[@]}; ++k)); do
  case "${args[k]}" in
    --protocol) protocol=${args[k + 1]:-} ;;
    --protocol=*) protocol=${args[k]#*=} ;;
    --trials | --runs) trials=${args[k + 1]:-} ;;
    --trials=* | --runs=*) trials=${args[k]#*=} ;;
  esac
done
if [ -z "$tasks" ]; then
  case "$protocol" in
    instance-lso) tasks=1 ;;
    instance-acf | category) tasks=$trials ;;
    "") echo "submit_trials.sh: --protocol is required" >&2; exit 1 ;;
    *) echo "submit_trials.sh: give --tasks for protocol $protocol (its number of splits)" >&2; exit 1 ;;
  esac
fi
case "$tasks" in '' | *[!0-9]* | 0) echo "submit_trials.sh: --tasks needs a positive number" >&2; exit 1 ;; esac
mkdir -p "$results/logs" "$results/trials"
script="$here/kdes_train_trials.sbatch"
common=(--parsable --kill-on-invalid-dep=yes "${extra[@]}")
arr=$(sbatch "${common[@]}" --job-name=kdes-trials --array="1-$tasks" --requeue \
  -o "$results/logs/trial-%A_%a.out" "$script" trial "$features" "$results" "$@")
arr=${arr%%;*}
echo "trials: job $arr (array 1-$tasks)"
merge_args=("${common[@]}" --dependency="afterok:$arr" --job-name=kdes-trials-merge -o "$results/logs/merge-%j.out")
if [ "$wait" = 1 ]; then
  # sbatch --wait returns when the job ends; its state says how (a job cancelled because
  # a dependency failed can end with exit code 0).
  rc=0
  m=$(sbatch "${merge_args[@]}" --wait "$script" merge "$features" "$results") || rc=$?
  m=${m%%;*}
  echo "merge: job $m"
  state=$(scontrol -o show job "$m" 2>/dev/null | sed -n 's/.*JobState=\([A-Z_]*\).*/\1/p')
  if [ "$rc" -ne 0 ] || [ "$state" != COMPLETED ]; then
    echo "submit: the merge job $m ended ${state:-in an unknown state} (exit $rc); see the logs in $results/logs" >&2
    exit $((rc ? rc : 1))
  fi
  echo "merged: $results/metrics.json"
  exit 0
fi
m=$(sbatch "${merge_args[@]}" "$script" merge "$features" "$results")
echo "merge: job ${m%%;*}"
