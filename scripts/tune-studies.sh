#!/usr/bin/env bash
# The tuning studies of an experiment, one `auvlab tune` study per learner, in order, each resumed when
# its journal is already there: the same trials, episodes, budgets and evaluation episodes for every
# learner (docs/tuning.md). Rerun the same command after an interruption; finished studies are skipped.
# Keep OUT outside the work tree; pack it with scripts/pack-experiment.py to continue elsewhere.
#
#   scripts/tune-studies.sh OUT SCENE LEARNER... [-- TUNE_OPTION...]
#   e.g. scripts/tune-studies.sh ../studies scenes/tracking_18d.yaml dhea_mecd dqn mpdqn -- --jobs 1
#
# Each study goes to OUT/<learner>/ (STUDY_DIR of `auvlab tune`); OUT/<learner>.log has its progress.
# The protocol's settings are fixed here (16 trials of 150 episodes, greedy evaluations of 20 episodes
# after 50, 100 and 150); TUNE_OPTION adds to them (--jobs N, --set agent.params.X=V).
# AUVLAB (default build/bin/auvlab) names the binary: a pinned build keeps the studies on one binary.
set -euo pipefail
[ $# -ge 3 ] || { sed -n 2,13p "$0"; exit 2; }
out=$1 scene=$2
shift 2
learners=()
while [ $# -gt 0 ] && [ "$1" != "--" ]; do learners+=("$1"); shift; done
[ "${1:-}" = "--" ] && shift
ROOT="$(cd "$(dirname "$0")/.." && pwd)"
AUVLAB="${AUVLAB:-$ROOT/build/bin/auvlab}"
export OPENBLAS_NUM_THREADS=1 OMP_NUM_THREADS=1
mkdir -p "$out"
for learner in "${learners[@]}"; do
  dir="$out/$learner"
  if [ -f "$dir/study.json" ] && python3 -c '
import json, sys
s = json.load(open(sys.argv[1]))
sys.exit(0 if s.get("counts", {}).get("counted", 0) >= s["trials"] else 1)' "$dir/study.json"; then
    echo "tune-studies: $learner done" >&2
    continue
  fi
  resume=()
  [ -f "$dir/journal.log" ] && resume=(--resume)
  echo "tune-studies: $learner (${resume[*]:-new})" >&2
  "$AUVLAB" tune "$scene" --agent "$learner" --trials 16 --episodes 150 --eval-at 50,100,150 \
    --eval-episodes 20 --out "$dir" "${resume[@]}" "$@" 2>>"$out/$learner.log"
done
