#!/usr/bin/env bash
# Builds the benchmarks and prints their table (one core, pinned where taskset exists).
# Extra arguments go to every benchmark binary (e.g. --benchmark_filter=EnvStep).
source "$(dirname "$0")/common.sh"
auvlab_build
PIN=""
command -v taskset >/dev/null && PIN="taskset -c 0"
for b in "$BUILD_DIR"/bin/bench_*; do
  echo "== $(basename "$b")"
  $PIN "$b" --benchmark_min_time=0.5 "$@"
done
# The Python peer of the DHEA-MECD networks (same architecture and widths), when python3-torch is there.
if /usr/bin/python3 -c "import torch" 2>/dev/null; then
  echo "== bench/peer/dhea_mecd_peer.py (Python PyTorch)"
  $PIN /usr/bin/python3 "$ROOT/bench/peer/dhea_mecd_peer.py"
else
  echo "(python3-torch not installed: apt-get install python3-torch for the Python peer)"
fi
