#!/usr/bin/env bash
# Hard stops lose nothing: `kill -9` of `auvlab train`, `auvlab run` and `auvlab experiment` at a random
# moment, then the same command again (with --resume for train and run), must end with the files an
# uninterrupted run writes, byte for byte.
#
#   scripts/crash-test.sh [TRIALS] [SEED]      # default 20 trials, seed 1; CI runs 3 (one per command)
#
# Trial i stops command i mod 3 once, at a moment drawn uniformly over that command's uninterrupted wall
# time (seeded by SEED, so a failing trial can be replayed), resumes it to the end and compares every
# episodes.csv, trajectory and checkpoint file with the uninterrupted run's. Timing fields (summary.json,
# cell.json) are not compared. Needs a built tree (BUILD_DIR, default build/).
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
BUILD_DIR="${BUILD_DIR:-$ROOT/build}"
AUVLAB="$BUILD_DIR/bin/auvlab"
TRIALS="${1:-20}"
SEED="${2:-1}"
WORK="$(mktemp -d "${TMPDIR:-/tmp}/auvlab-crash.XXXXXX")"
trap 'rm -rf "$WORK"' EXIT
export OPENBLAS_NUM_THREADS=1
cd "$ROOT"

# Small jobs that still cross every write: checkpoints every 3 episodes, trajectories, two cells.
cat > "$WORK/experiment.yaml" <<EOF
name: crash-test
scenes: [{label: basic, file: $ROOT/scenes/learning_basic.yaml}]
agents: [{name: dqn}, {name: greedy}]
seeds: [1]
train_episodes: 12
eval_episodes: 4
checkpoint_every: 3
EOF
command_for() {  # KIND DIR -> the command line; train and run take --resume
  case "$1" in
    train) echo "$AUVLAB train scenes/learning_basic.yaml --agent dqn --episodes 15 --seed 1 --checkpoint-every 3 --keep-checkpoints 100 --quiet --out $2" ;;
    run) echo "$AUVLAB run scenes/tracking_9d.yaml --agent greedy --episodes 4 --seed 1 --quiet --out $2" ;;
    experiment) echo "$AUVLAB experiment $WORK/experiment.yaml --jobs 2 --quiet --out $2" ;;
  esac
}
resume_flag() { [ "$1" = experiment ] || echo --resume; }

# The files that must match: every episodes.csv, trajectory and checkpoint file, by relative path.
# Not optimizer.pt (and so not the manifest that lists its checksum): LibTorch keys an optimizer's saved
# state by tensor addresses, so two uninterrupted runs already write different bytes for the same state.
fingerprint() {
  (cd "$1" && find . -type f \( -name episodes.csv -o -path '*/trajectories/*' -o -path '*/checkpoints/ckpt-*' \) \
     -not -name '*.tmp*' -not -name optimizer.pt -not -name manifest.json | LC_ALL=C sort | xargs -r sha256sum)
}

declare -A REF_TIME
for kind in train run experiment; do
  t0=$(date +%s%N)
  $(command_for $kind "$WORK/ref-$kind") > "$WORK/ref-$kind.log" 2>&1
  REF_TIME[$kind]=$(( ($(date +%s%N) - t0) / 1000000 ))
  fingerprint "$WORK/ref-$kind" > "$WORK/ref-$kind.sum"
  echo "reference $kind: ${REF_TIME[$kind]} ms, $(wc -l < "$WORK/ref-$kind.sum") files"
done

RANDOM=$SEED
passed=0
for ((i = 0; i < TRIALS; ++i)); do
  kinds=(train run experiment)
  kind=${kinds[$((i % 3))]}
  dir="$WORK/trial-$i"
  at_ms=$(( (RANDOM * 32768 + RANDOM) % ${REF_TIME[$kind]} ))
  setsid $(command_for $kind "$dir") > "$dir.log" 2>&1 &
  pid=$!
  sleep "$(printf '%d.%03d' $((at_ms / 1000)) $((at_ms % 1000)))"
  kill -9 -- "-$pid" 2>/dev/null || true   # the whole process group: an experiment's cells too
  wait "$pid" 2>/dev/null || true
  $(command_for $kind "$dir") $(resume_flag $kind) >> "$dir.log" 2>&1 || { echo "trial $i ($kind): resume failed, see log:"; tail -5 "$dir.log"; continue; }
  fingerprint "$dir" > "$dir.sum"
  if diff -q "$WORK/ref-$kind.sum" "$dir.sum" > /dev/null; then
    passed=$((passed + 1))
    echo "trial $i: $kind killed at ${at_ms} ms, resumed: identical"
  else
    echo "trial $i: $kind killed at ${at_ms} ms, resumed: DIFFERENT"
    diff "$WORK/ref-$kind.sum" "$dir.sum" | head -10
  fi
done
echo "crash-test: $passed/$TRIALS identical"
[ "$passed" -eq "$TRIALS" ]
