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
. "$here/submit_common.sh"
submit_parse submit_extraction.sh '2,17p' 1 "$@"
set -- "${rest[@]}"
tasks=${tasks:-8}
if [ $# -lt 2 ]; then
  echo "usage: submit_extraction.sh [--tasks N] [--wait] [--sbatch OPTS] DATASET FEATURES_DIR [kdes_extract options...]" >&2
  exit 1
fi
submit_check_tasks submit_extraction.sh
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
submit_merge "$out/logs" "$out/features.h5" "${common[@]}" --dependency="afterok:$arr" \
  --job-name=kdes-merge -o "$out/logs/merge-%j.out" -- "$script" merge "$dataset" "$out" "$@"
