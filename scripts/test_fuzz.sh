#!/usr/bin/env bash
# Builds the libFuzzer harnesses (test/fuzz, cmake/kdesFuzz.cmake) with clang + ASan +
# UBSan in their own build directory and runs each for a bounded time as a ctest test
# (label "fuzz"). A crash, sanitizer report or leak fails the run; the reproducer is left in
# <build>/fuzz/artifacts/ (copy it into test/fuzz/corpus/<harness>/ once fixed).
# Called by scripts/test.sh when CI=true. Environment:
#   FUZZ_BUILD_DIR  build directory (default build-fuzz)
#   FUZZ_SECONDS    seconds per harness (default 30)
#   FUZZ_JOBS       parallel build/test jobs (default nproc)
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD_DIR=${FUZZ_BUILD_DIR:-build-fuzz}
SECONDS_EACH=${FUZZ_SECONDS:-30}
JOBS=${FUZZ_JOBS:-$(nproc)}
bash scripts/setup.sh clang libclang-rt-14-dev
. scripts/ccache_env.sh

start=$(date +%s)
cmake -S . -B "$BUILD_DIR" -DKDES_BUILD_FUZZ=ON -DKDES_SANITIZE=ON \
  -DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g1 -DNDEBUG" -DCMAKE_C_FLAGS_RELWITHDEBINFO="-O1 -g1 -DNDEBUG" \
  -DKDES_BUILD_TESTS=OFF -DKDES_BUILD_BENCH=OFF -DKDES_BUILD_APPS=OFF -DKDES_WERROR=OFF \
  -DKDES_FUZZ_SECONDS="$SECONDS_EACH" "${LAUNCHER[@]}"
cmake --build "$BUILD_DIR" -j"$JOBS" --target kdes_fuzz
built=$(date +%s)
log="$BUILD_DIR/fuzz-ctest.log"
set +e
ctest --test-dir "$BUILD_DIR" -L fuzz -j"$JOBS" --output-on-failure 2>&1 | tee "$log"
status=${PIPESTATUS[0]}
set -e
end=$(date +%s)
# Executions per harness, from libFuzzer's final stats in ctest's log.
awk '/^[0-9]+\/[0-9]+ Testing: /{name=$3} /^stat::number_of_executed_units:/{runs=$2}
     /^stat::new_units_added:/{printf "test_fuzz: %-20s %10d executions, %5d new units\n", name, runs, $2}' \
  "$BUILD_DIR/Testing/Temporary/LastTest.log" || true
echo "test_fuzz: build $((built - start)) s, fuzzing $((end - built)) s"
if [ "$status" -ne 0 ]; then
  echo "test_fuzz: FAILED (reproducers in $BUILD_DIR/fuzz/artifacts/)" >&2
  exit 1
fi
echo "test_fuzz: every harness ran ${SECONDS_EACH} s without a finding"
