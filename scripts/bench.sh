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
