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
# The Python yardsticks (python3-torch): the DHEA-MECD networks in Python PyTorch against the C++
# learner, and a DQN training loop written in plain Python over auvlab.Env against `auvlab train`.
if /usr/bin/python3 -c "import torch" 2>/dev/null; then
  echo "== bench/peer/compare.py (the C++ learner and its Python peer)"
  $PIN /usr/bin/python3 "$ROOT/bench/peer/compare.py" "$BUILD_DIR"
  echo "== bench/peer/dqn_loop.py (DQN in plain Python PyTorch over auvlab.Env)"
  AUVLAB_BINARY="$BUILD_DIR/bin/auvlab" PYTHONPATH="$BUILD_DIR/python" $PIN /usr/bin/python3 "$ROOT/bench/peer/dqn_loop.py"
else
  echo "(python3-torch not installed: scripts/install-deps.sh installs it, for the Python yardsticks)"
fi
