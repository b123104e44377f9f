#!/usr/bin/env bash
# Builds kdes with AddressSanitizer + UndefinedBehaviorSanitizer in its own build
# directory and runs the whole ctest suite there; any sanitizer report fails the run.
# Called by scripts/test.sh when CI=true. Environment:
#   SAN_BUILD_DIR  build directory (default build-asan)
#   SAN_JOBS       parallel build/test jobs (default nproc)
set -euo pipefail
cd "$(dirname "$0")/.."
ROOT=$(pwd)
BUILD_DIR=${SAN_BUILD_DIR:-build-asan}
JOBS=${SAN_JOBS:-$(nproc)}
SUPP="$ROOT/test/sanitizers/lsan.supp"
. scripts/ccache_env.sh

start=$(date +%s)
# -Werror stays with the Release build (scripts/build.sh): GCC's sanitizer
# instrumentation produces extra flow-analysis warnings that say nothing about the code.
# No Python module (-DKDES_BUILD_PYTHON=OFF): an ASan-instrumented extension cannot be
# loaded into the uninstrumented python3 (the ASan runtime must come first in the process;
# it would need LD_PRELOAD of libasan into the interpreter); the Release pass tests it.
# -O1 -g1 (line tables only): the usual ASan setting; full -g adds much to the compile
# and link time of the PCL-heavy translation units for nothing a stack trace needs.
cmake -S . -B "$BUILD_DIR" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DKDES_SANITIZE=ON \
  -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g1 -DNDEBUG" -DCMAKE_C_FLAGS_RELWITHDEBINFO="-O1 -g1 -DNDEBUG" \
  -DKDES_BUILD_TESTS=ON -DKDES_BUILD_BENCH=OFF -DKDES_WERROR=OFF -DKDES_BUILD_PYTHON=OFF "${LAUNCHER[@]}"
cmake --build "$BUILD_DIR" -j"$JOBS"
built=$(date +%s)

# Any report is fatal: ASan aborts on the first error, UBSan checks are built
# non-recoverable (-fno-sanitize-recover=undefined) and halt here too, LSan runs at exit.
export ASAN_OPTIONS="halt_on_error=1:detect_leaks=1:abort_on_error=0:exitcode=86:strict_string_checks=1:detect_stack_use_after_return=0:check_initialization_order=1:verify_asan_link_order=0"
export UBSAN_OPTIONS="halt_on_error=1:print_stacktrace=1:exitcode=87"
export LSAN_OPTIONS="suppressions=$SUPP:print_suppressions=0"
# One OpenMP thread per test keeps the two cores shared between parallel tests.
export OMP_NUM_THREADS=${OMP_NUM_THREADS:-1}

log="$BUILD_DIR/sanitizer-ctest.log"
set +e
ctest --test-dir "$BUILD_DIR" -j"$JOBS" --output-on-failure --timeout 1800 2>&1 | tee "$log"
status=${PIPESTATUS[0]}
set -e
# A report inside a test that still exited 0 (e.g. a forked child) fails the run too.
if grep -Eq '(ERROR: (AddressSanitizer|LeakSanitizer)|runtime error:)' "$log"; then
  echo "test_sanitizers: sanitizer report found in $log" >&2
  status=1
fi
end=$(date +%s)
echo "test_sanitizers: build $((built - start)) s, tests $((end - built)) s, total $((end - start)) s"
if [ "$status" -ne 0 ]; then
  echo "test_sanitizers: FAILED" >&2
  exit 1
fi
echo "test_sanitizers: all tests passed under ASan+UBSan"
