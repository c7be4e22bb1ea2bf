# Shared by the scripts: install what is missing, then configure and build auvlab into $BUILD_DIR.
# Sourced, not run. Honours BUILD_DIR (default: build), AUVLAB_WERROR (ON in CI), JOBS (default: nproc).
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
BUILD_DIR="${BUILD_DIR:-$ROOT/build}"
JOBS="${JOBS:-$(nproc)}"
# One BLAS thread: with 2 torch threads on 2 cores more threads make updates slower (docs/dependencies.md).
export OPENBLAS_NUM_THREADS="${OPENBLAS_NUM_THREADS:-1}"

auvlab_build() {
  bash "$ROOT/scripts/install-deps.sh"
  local werror="${AUVLAB_WERROR:-OFF}"
  if [ "${CI:-}" = "true" ]; then werror=ON; fi
  cmake -S "$ROOT" -B "$BUILD_DIR" -G Ninja -DCMAKE_BUILD_TYPE=Release -DAUVLAB_WERROR="$werror" >/dev/null
  cmake --build "$BUILD_DIR" -j "$JOBS" "$@"
}
