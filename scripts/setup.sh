#!/usr/bin/env bash
# Installs every Debian bookworm package kdes needs to build, test and benchmark, plus
# any package named on the command line.
# Runs apt-get only when something is missing (so repeated runs are fast). Needs root.
set -euo pipefail

PACKAGES=(
  cmake make g++ pkg-config ca-certificates ccache
  libeigen3-dev libpcl-dev libflann-dev libopencv-dev
  libsvm-dev liblinear-dev libopenblas-dev
  libhdf5-dev nlohmann-json3-dev libcli11-dev libyaml-dev libxxhash-dev libpng-dev
  libgtest-dev libbenchmark-dev
  liblinear-tools libsvm-tools   # tests compare the wrappers with the libraries' own tools
  pybind11-dev python3-pybind11 python3-dev   # the kdes Python module (python/)
  python3-numpy python3-pytest python3-sklearn  # its tests and docs/python.md's example
)
# Extra packages a caller needs (e.g. scripts/test_fuzz.sh: clang and its libFuzzer runtime).
PACKAGES+=("$@")

missing=()
for p in "${PACKAGES[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done
if ((${#missing[@]})); then
  echo "setup: installing ${#missing[@]} package(s): ${missing[*]}"
  SUDO=""
  if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
  export DEBIAN_FRONTEND=noninteractive
  $SUDO apt-get update
  $SUDO apt-get install -y --no-install-recommends "${missing[@]}"
else
  echo "setup: all ${#PACKAGES[@]} packages present"
fi
