#!/usr/bin/env bash
# One step of a protocol evaluated trial by trial under Slurm (submitted by
# submit_trials.sh; see docs/cli.md, "Slurm").
#
#   sbatch --array=1-N kdes_train_trials.sbatch trial FEATURES_DIR RESULTS_DIR [kdes_train options...]
#   sbatch kdes_train_trials.sbatch merge FEATURES_DIR RESULTS_DIR
#
# trial: array task I evaluates split I of the protocol alone
#        (kdes_train FEATURES_DIR --only-trial I ... --json RESULTS_DIR/trials/trial-I.json).
#        The options (--protocol, --trials, --seed, --descriptors, --combine, ...) must be
#        the same in every task. Requeue-safe: a rerun rewrites its own file atomically.
# merge: merges RESULTS_DIR/trials/trial-*.json into RESULTS_DIR/metrics.json and the
#        report RESULTS_DIR/report/ (kdes_train --merge-trials): the JSON and report one
#        kdes_train run over every split writes, number for number.
# kdes_train is taken from KDES_BIN when set, otherwise from PATH.
#SBATCH --job-name=kdes-trials
#SBATCH --requeue
#SBATCH --open-mode=append
#SBATCH --cpus-per-task=1
set -euo pipefail
step=${1:?step: trial or merge}
features=${2:?FEATURES_DIR}
results=${3:?RESULTS_DIR}
shift 3
exe=${KDES_BIN:+$KDES_BIN/}kdes_train
case "$step" in
  trial)
    i=${SLURM_ARRAY_TASK_ID:?the trial step is an array task (sbatch --array=1-N)}
    mkdir -p "$results/trials"
    exec "$exe" "$features" --threads "${SLURM_CPUS_PER_TASK:-1}" "$@" --only-trial "$i" \
      --json "$results/trials/trial-$i.json"
    ;;
  merge)
    shopt -s nullglob
    files=("$results"/trials/trial-*.json)
    if [ ${#files[@]} -eq 0 ]; then
      echo "kdes_train_trials.sbatch: no trial files in $results/trials" >&2
      exit 2
    fi
    exec "$exe" --merge-trials "${files[@]}" --json "$results/metrics.json" --report "$results/report"
    ;;
  *)
    echo "kdes_train_trials.sbatch: unknown step \"$step\" (trial or merge)" >&2
    exit 1
    ;;
esac
