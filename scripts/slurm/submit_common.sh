# Shared by submit_extraction.sh and submit_trials.sh (sourced, not run): their common
# options and the dependent merge job. Needs bash; the caller sets `set -euo pipefail`.

# submit_parse NAME HELP_LINES ALLOW_NO_CODEBOOKS ARGS...
# Reads --tasks N, --wait, --sbatch "OPTIONS" (and --no-codebooks when allowed) from the
# front of ARGS. Sets: tasks (empty if not given), wait (0/1), codebooks (0/1), extra
# (array of sbatch options), rest (array: the arguments after the options).
submit_parse() {
  local name=$1 help=$2 allow_no_codebooks=$3
  shift 3
  tasks="" wait=0 codebooks=1 extra=()
  while [ $# -gt 0 ]; do
    case "$1" in
      --tasks) tasks=${2:?"$name: --tasks needs a value"}; shift 2 ;;
      --wait) wait=1; shift ;;
      --sbatch) read -r -a extra <<<"${2:?"$name: --sbatch needs a value"}"; shift 2 ;;
      --no-codebooks)
        if [ "$allow_no_codebooks" != 1 ]; then echo "$name: unknown option $1 (see --help)" >&2; exit 1; fi
        codebooks=0; shift ;;
      -h|--help) sed -n "$help" "$0"; exit 0 ;;
      --) shift; break ;;
      -*) echo "$name: unknown option $1 (see --help)" >&2; exit 1 ;;
      *) break ;;
    esac
  done
  rest=("$@")
}

# submit_check_tasks NAME: exits unless $tasks is a positive number.
submit_check_tasks() {
  case "$tasks" in '' | *[!0-9]* | 0) echo "$1: --tasks needs a positive number" >&2; exit 1 ;; esac
}

# submit_merge LOG_DIR RESULT SBATCH_OPTIONS... -- SCRIPT ARGS...
# Submits the merge job. With wait=1 waits for it (sbatch --wait) and exits non-zero unless
# it COMPLETED (a job cancelled because a dependency failed can end with exit code 0),
# else prints "merged: RESULT"; with wait=0 prints its id and returns.
submit_merge() {
  local logs=$1 result=$2
  shift 2
  local opts=()
  while [ "$1" != -- ]; do opts+=("$1"); shift; done
  shift
  if [ "$wait" = 1 ]; then
    local rc=0 m state
    m=$(sbatch "${opts[@]}" --wait "$@") || rc=$?
    m=${m%%;*}
    echo "merge: job $m"
    state=$(scontrol -o show job "$m" 2>/dev/null | sed -n 's/.*JobState=\([A-Z_]*\).*/\1/p')
    if [ "$rc" -ne 0 ] || [ "$state" != COMPLETED ]; then
      echo "submit: the merge job $m ended ${state:-in an unknown state} (exit $rc); see the logs in $logs" >&2
      exit $((rc ? rc : 1))
    fi
    echo "merged: $result"
    exit 0
  fi
  local m
  m=$(sbatch "${opts[@]}" "$@")
  echo "merge: job ${m%%;*}"
}
