#!/usr/bin/env bash
# One step of a sharded kdes_extract run under Slurm (submitted by submit_extraction.sh,
# which chains the steps with dependencies; see docs/cli.md, "Slurm").
#
#   sbatch kdes_extract.sbatch codebooks DATASET FEATURES_DIR [kdes_extract options...]
#   sbatch --array=1-N kdes_extract.sbatch shard DATASET FEATURES_DIR [options...]
#   sbatch kdes_extract.sbatch merge DATASET FEATURES_DIR [options...]
#
# codebooks: learns the codebooks once (--stage codebooks) into FEATURES_DIR/codebooks.h5.
# shard:     array task I of N describes the frames of shard I/N into FEATURES_DIR/parts
#            (--stage parts). Requeue-safe: a task killed and run again (scontrol requeue,
#            preemption, node failure) resumes from its own complete part files.
# merge:     merges every part into FEATURES_DIR/features.h5 (--stage merge); exit 2 if
#            frames are missing.
# The options must be the same in every step (they define the folder's configuration).
# kdes_extract is taken from KDES_BIN when set, otherwise from PATH.
#SBATCH --job-name=kdes-extract
#SBATCH --requeue
#SBATCH --open-mode=append
#SBATCH --cpus-per-task=1
set -euo pipefail
step=${1:?step: codebooks, shard or merge}
dataset=${2:?DATASET}
out=${3:?FEATURES_DIR}
shift 3
exe=${KDES_BIN:+$KDES_BIN/}kdes_extract
threads=${SLURM_CPUS_PER_TASK:-1}
case "$step" in
  codebooks)
    exec "$exe" "$dataset" -o "$out" --threads "$threads" --stage codebooks "$@"
    ;;
  shard)
    : "${SLURM_ARRAY_TASK_ID:?the shard step is an array task (sbatch --array=1-N)}"
    n=${SLURM_ARRAY_TASK_COUNT:?}
    echo "kdes_extract.sbatch: shard $SLURM_ARRAY_TASK_ID/$n (job ${SLURM_ARRAY_JOB_ID:-?}, restart ${SLURM_RESTART_COUNT:-0})" >&2
    rc=0
    "$exe" "$dataset" -o "$out" --threads "$threads" --stage parts --shard "$SLURM_ARRAY_TASK_ID/$n" "$@" || rc=$?
    # Exit 3: some frames could not be described; they are recorded in the parts and
    # listed in the merged store. The shard itself is complete, so the merge may run.
    if [ "$rc" -eq 3 ]; then
      echo "kdes_extract.sbatch: shard $SLURM_ARRAY_TASK_ID/$n skipped some frames (listed in the store)" >&2
      rc=0
    fi
    exit "$rc"
    ;;
  merge)
    exec "$exe" "$dataset" -o "$out" --threads "$threads" --stage merge "$@"
    ;;
  *)
    echo "kdes_extract.sbatch: unknown step \"$step\" (codebooks, shard or merge)" >&2
    exit 1
    ;;
esac
