#!/usr/bin/env bash
# The test command of the README: installs the packages, builds, runs the whole ctest
# suite and scripts/test_slurm.sh (Slurm recipes, GNU parallel). With CI=true it adds the
# sanitizer pass (scripts/test_sanitizers.sh: the whole suite again under ASan+UBSan) and
# the bounded fuzzing pass (scripts/test_fuzz.sh).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
bash scripts/build.sh -DKDES_BUILD_TESTS=ON -DKDES_BUILD_BENCH=ON
ctest --test-dir "${BUILD_DIR:-build}" -j"$(nproc)" --output-on-failure --timeout 900
# The Slurm recipes against a one-node Slurm started on localhost, and the GNU parallel
# line (root: it starts munged, slurmctld and slurmd; installs them if missing).
bash scripts/test_slurm.sh
if [ "${CI:-}" = "true" ] && [ -x scripts/test_sanitizers.sh ]; then
  bash scripts/test_sanitizers.sh
fi
if [ "${CI:-}" = "true" ] && [ -x scripts/test_fuzz.sh ]; then
  bash scripts/test_fuzz.sh
fi
echo "test: all tests passed"
