# Sourced by the build scripts (build.sh, test_sanitizers.sh, test_fuzz.sh) at the checkout's
# root: sets LAUNCHER (cmake options) to compile through ccache when it is installed.
LAUNCHER=()
if command -v ccache >/dev/null 2>&1; then
  LAUNCHER=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache)
  # Paths relative to the checkout, so another clone of the same commit reuses the cache.
  export CCACHE_BASEDIR="${CCACHE_BASEDIR:-$(pwd)}" CCACHE_NOHASHDIR=true
fi
