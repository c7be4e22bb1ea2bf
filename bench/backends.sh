#!/usr/bin/env bash
# The same small experiment through both backends of `auvlab experiment` on this machine: wall time of
# each and Slurm's scheduling overhead per cell. Starts its own single-node Slurm
# (scripts/slurm-local.sh) in a temporary directory and stops it again.
#
#   bench/backends.sh [CELLS_PER_AGENT]    # default 4: 4 DHEA-MECD cells + 4 greedy cells, 2 at a time
#
# Prints one table row per backend and checks that both wrote the same episodes.csv files.
set -euo pipefail
ROOT="$(cd "$(dirname "$0")/.." && pwd)"
BIN="${BUILD_DIR:-$ROOT/build}/bin/auvlab"
N=${1:-4}
WORK=$(mktemp -d)
trap 'bash "$ROOT/scripts/slurm-local.sh" stop "$WORK/cluster" >/dev/null || true; rm -rf "$WORK"' EXIT
eval "$(bash "$ROOT/scripts/slurm-local.sh" start "$WORK/cluster")"
seeds=$(seq -s, 1 "$N")
cat >"$WORK/grid.yaml" <<YAML
name: backends
seeds: [$seeds]
train_episodes: 20
eval_episodes: 10
checkpoint_every: 5
scenes:
  - {file: $ROOT/scenes/learning_basic.yaml, label: basic, set: {episode.max_steps: 60}}
agents:
  - {name: dhea_mecd, params: {warmup_steps: 60, batch_size: 32}}
  - {name: greedy}
YAML
cells=$((2 * N))

t0=$(date +%s.%N)
"$BIN" experiment "$WORK/grid.yaml" --out "$WORK/local" --jobs 2 --quiet >/dev/null 2>&1
t_local=$(awk -v a="$t0" -v b="$(date +%s.%N)" 'BEGIN {print b - a}')

t0=$(date +%s.%N)
"$BIN" experiment "$WORK/grid.yaml" --out "$WORK/slurm" --backend slurm --max-parallel 2 >/dev/null 2>&1
until "$BIN" experiment "$WORK/slurm" --status --json | grep -q "\"done\": $cells"; do sleep 0.2; done
t_slurm=$(awk -v a="$t0" -v b="$(date +%s.%N)" 'BEGIN {print b - a}')

same=yes
for f in $(cd "$WORK/local" && find cells -name episodes.csv); do
  cmp -s "$WORK/local/$f" "$WORK/slurm/$f" || same=no
done
awk -v l="$t_local" -v s="$t_slurm" -v n="$cells" -v same="$same" 'BEGIN {
  print "| backend | cells | wall time (s) | per cell, 2 at a time (s) |"
  print "|---|---|---|---|"
  printf "| local (--jobs 2) | %d | %.1f | %.2f |\n", n, l, 2 * l / n
  printf "| slurm (--max-parallel 2) | %d | %.1f | %.2f |\n", n, s, 2 * s / n
  printf "Slurm overhead per cell: %.2f s; episodes.csv files identical: %s\n", 2 * (s - l) / n, same
}'
