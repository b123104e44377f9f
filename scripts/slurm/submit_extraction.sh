#!/usr/bin/env bash
# Submits a sharded kdes_extract run to Slurm as three chained jobs:
#   1. codebooks (one job),
#   2. an array of N shard tasks (--dependency=afterok:1, --requeue),
#   3. the merge (--dependency=afterok:2),
# all running kdes_extract.sbatch (beside this script). Prints the three job ids.
#
#   submit_extraction.sh [--tasks N] [--wait] [--sbatch "OPTIONS"] [--codebooks-job ID]
#                        DATASET FEATURES_DIR [kdes_extract options...]
#
#   --tasks N           array tasks (shards), default 8
#   --wait              wait for the merge job (sbatch --wait); exit with its status
#   --sbatch "OPTIONS"  extra sbatch options for every job (partition, time, memory, ...)
#   --no-codebooks      skip step 1 (FEATURES_DIR/codebooks.h5 exists already, or the
#                       options pass --codebooks FROM_DIR)
# Logs: FEATURES_DIR/logs/<step>-<job>_<task>.out. kdes_extract is taken from KDES_BIN
# when set (exported to the jobs), otherwise from PATH on the compute nodes.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
tasks=8
wait=0
codebooks=1
extra=()
while [ $# -gt 0 ]; do
  case "$1" in
    --tasks) tasks=${2:?}; shift 2 ;;
    --wait) wait=1; shift ;;
    --sbatch) read -r -a extra <<<"${2:?}"; shift 2 ;;
    --no-codebooks) codebooks=0; shift ;;
    -h|--help) sed -n '2,17p' "$0"; exit 0 ;;
    --) shift; break ;;
    -*) echo "submit_extraction.sh: unknown option $1 (see --help)" >&2; exit 1 ;;
    *) break ;;
  esac
done
if [ $# -lt 2 ]; then
  echo "usage: submit_extraction.sh [--tasks N] [--wait] [--sbatch OPTS] DATASET FEATURES_DIR [kdes_extract options...]" >&2
  exit 1
fi
case "$tasks" in '' | *[!0-9]* | 0) echo "submit_extraction.sh: --tasks needs a positive number" >&2; exit 1 ;; esac
dataset=$1 out=$2
shift 2
mkdir -p "$out/logs"
script="$here/kdes_extract.sbatch"
common=(--parsable --kill-on-invalid-dep=yes "${extra[@]}")

dep=()
if [ "$codebooks" = 1 ]; then
  cb=$(sbatch "${common[@]}" --job-name=kdes-codebooks -o "$out/logs/codebooks-%j.out" \
    "$script" codebooks "$dataset" "$out" "$@")
  cb=${cb%%;*}
  echo "codebooks: job $cb"
  dep=(--dependency="afterok:$cb")
fi
arr=$(sbatch "${common[@]}" "${dep[@]}" --job-name=kdes-shards --array="1-$tasks" --requeue \
  -o "$out/logs/shard-%A_%a.out" "$script" shard "$dataset" "$out" "$@")
arr=${arr%%;*}
echo "shards: job $arr (array 1-$tasks)"
merge_args=("${common[@]}" --dependency="afterok:$arr" --job-name=kdes-merge -o "$out/logs/merge-%j.out")
if [ "$wait" = 1 ]; then
  # sbatch --wait returns when the job ends; its state says how (a job cancelled because
  # a dependency failed can end with exit code 0).
  rc=0
  m=$(sbatch "${merge_args[@]}" --wait "$script" merge "$dataset" "$out" "$@") || rc=$?
  m=${m%%;*}
  echo "merge: job $m"
  state=$(scontrol -o show job "$m" 2>/dev/null | sed -n 's/.*JobState=\([A-Z_]*\).*/\1/p')
  if [ "$rc" -ne 0 ] || [ "$state" != COMPLETED ]; then
    echo "submit: the merge job $m ended ${state:-in an unknown state} (exit $rc); see the logs in $out/logs" >&2
    exit $((rc ? rc : 1))
  fi
  echo "merged: $out/features.h5"
  exit 0
fi
m=$(sbatch "${merge_args[@]}" "$script" merge "$dataset" "$out" "$@")
echo "merge: job ${m%%;*}"
