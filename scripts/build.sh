#!/usr/bin/env bash
# Configures and builds kdes (Release) into ${BUILD_DIR:-build}. Extra arguments go to cmake.
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD_DIR=${BUILD_DIR:-build}
. scripts/ccache_env.sh
# Debian's interpreter: python3-numpy, python3-pybind11 and python3-pytest are installed for it
# (a python3 earlier on PATH, e.g. pyenv's, has none of them). -DPython_EXECUTABLE=... overrides.
PYTHON=()
if [ -x /usr/bin/python3 ]; then PYTHON=(-DPython_EXECUTABLE=/usr/bin/python3); fi
cmake -S . -B "$BUILD_DIR" -DCMAKE_BUILD_TYPE=${BUILD_TYPE:-Release} -DKDES_WERROR=${KDES_WERROR:-ON} "${LAUNCHER[@]}" "${PYTHON[@]}" "$@"
cmake --build "$BUILD_DIR" -j"$(nproc)"
