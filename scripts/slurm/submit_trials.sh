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
. "$here/submit_common.sh"
submit_parse submit_trials.sh '2,16p' 0 "$@"
set -- "${rest[@]}"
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
submit_check_tasks submit_trials.sh
mkdir -p "$results/logs" "$results/trials"
script="$here/kdes_train_trials.sbatch"
common=(--parsable --kill-on-invalid-dep=yes "${extra[@]}")
arr=$(sbatch "${common[@]}" --job-name=kdes-trials --array="1-$tasks" --requeue \
  -o "$results/logs/trial-%A_%a.out" "$script" trial "$features" "$results" "$@")
arr=${arr%%;*}
echo "trials: job $arr (array 1-$tasks)"
submit_merge "$results/logs" "$results/metrics.json" "${common[@]}" --dependency="afterok:$arr" \
  --job-name=kdes-trials-merge -o "$results/logs/merge-%j.out" -- "$script" merge "$features" "$results"
