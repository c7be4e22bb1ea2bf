#!/usr/bin/env bash
# Seeded outputs of two auvlab binaries, compared byte for byte: for every learner `auvlab plugins`
# lists, a short seeded `auvlab train` (with a warm-up short enough that updates happen), then `auvlab
# run` of its checkpoint; for every built-in agent and planner tracker a seeded `auvlab run`; and the
# supervisor once over an agent and once over a learner in training; then one experiment of them all
# (scripts/compare-runs.py compares its cells). Each run's episodes.csv of NEW is compared with OLD's
# (`cmp`); a summary line per run, and exit 1 when any differ.
#
#   scripts/seeded-identity.sh OLD_AUVLAB NEW_AUVLAB OUT [SCENE] [EPISODES]
#   e.g. scripts/seeded-identity.sh ../pinned/build/bin/auvlab build/bin/auvlab /tmp/identity
#
# A learner alias that OLD does not list is reported as `new only` and not compared.
# OUT/old/NAME and OUT/new/NAME are the run directories. SCENE defaults to scenes/learning_basic.yaml,
# EPISODES to 6.
set -euo pipefail
[ $# -ge 3 ] || { sed -n 2,12p "$0"; exit 2; }
old=$1 new=$2 out=$3
ROOT="$(cd "$(dirname "$0")/.." && pwd)"
scene=$(realpath "${4:-$ROOT/scenes/learning_basic.yaml}")  # absolute: the experiment file lives in OUT
episodes=${5:-6}
export OPENBLAS_NUM_THREADS=1 OMP_NUM_THREADS=1
seed=900123

kinds() { "$new" plugins | awk -v k="[$1]" '$2 == k {print $1}'; }
# Learners both binaries list (an alias only NEW has is reported, not compared).
common_learners() { "$old" plugins | awk '$2 == "[learner]" {print $1}' | grep -xF -f - <(kinds learner); }
# The --set that makes a learner update within a few episodes, for the parameters it declares.
warmup() {
  local declared
  declared=$("$new" plugins | awk -v a="$1" '$1 == a {on = 1; next} /^[^ ]/ {on = 0} on')
  if grep -q -- "- warmup_steps" <<<"$declared"; then echo "--set agent.params.warmup_steps=64"; fi
  if grep -q -- "- rollout_steps" <<<"$declared"; then echo "--set agent.params.rollout_steps=64"; fi
}

failed=0
compare() {  # NAME: the two episodes.csv files
  if cmp -s "$out/old/$1/episodes.csv" "$out/new/$1/episodes.csv"; then
    echo "identical  $1 ($(($(wc -l <"$out/new/$1/episodes.csv") - 1)) episodes)"
  else
    echo "DIFFERENT  $1"
    failed=1
  fi
}
both() {  # NAME COMMAND ARGS...: the command with each binary, into OUT/{old,new}/NAME
  local name=$1
  shift
  for side in old new; do
    local bin=$old
    [ $side = new ] && bin=$new
    rm -rf "${out:?}/$side/$name"
    mkdir -p "$out/$side"
    "$bin" "$@" --out "$out/$side/$name" --quiet >"$out/$side/$name.log" 2>&1 ||
      { echo "FAILED     $name ($side): see $out/$side/$name.log"; failed=1; }
  done
}

for learner in $(kinds learner); do
  if ! common_learners | grep -qx "$learner"; then
    echo "new only   $learner (not compared)"
    continue
  fi
  # shellcheck disable=SC2046
  both "train_$learner" train "$scene" --agent "$learner" --episodes "$episodes" --seed $seed $(warmup "$learner")
  compare "train_$learner"
  for side in old new; do
    bin=$old
    [ $side = new ] && bin=$new
    rm -rf "${out:?}/$side/run_$learner"
    "$bin" run "$scene" --checkpoint "$out/$side/train_$learner/checkpoints" --episodes "$episodes" \
      --seed $seed --no-trajectories --quiet --out "$out/$side/run_$learner" >"$out/$side/run_$learner.log" 2>&1 ||
      { echo "FAILED     run_$learner ($side)"; failed=1; }
  done
  compare "run_$learner"
done
# A planner tracker's plans end after a fixed number of iterations when both binaries know the
# parameter (a time budget ends where the clock says: the same seed plans less on a loaded machine).
iterations=
for bin in "$old" "$new"; do
  probe=$(mktemp -d)
  "$bin" run "$scene" --agent rrtconnect --set agent.params.plan_iterations=3000 --episodes 1 \
    --set episode.max_steps=1 --no-trajectories --quiet --out "$probe/run" >/dev/null 2>&1 && iterations+=y
  rm -rf "$probe"
done
budget() {
  if [ "$iterations" = yy ] && kinds planner | grep -qx -- "$1"; then echo "--set agent.params.plan_iterations=3000"; fi
}
for agent in $(kinds agent) $(kinds planner); do
  # shellcheck disable=SC2046
  both "run_$agent" run "$scene" --agent "$agent" --episodes "$episodes" --seed $seed --no-trajectories \
    $(budget "$agent")
  compare "run_$agent"
done
both run_greedy_supervised run "$scene" --agent greedy --supervisor rrtconnect --episodes "$episodes" --seed $seed \
  --no-trajectories
compare run_greedy_supervised
both run_adversary_supervised run "$scene" --agent adversary --supervisor rrtconnect --episodes "$episodes" \
  --seed $seed --no-trajectories
compare run_adversary_supervised
# shellcheck disable=SC2046
both train_dqn_supervised train "$scene" --agent dqn --supervisor rrtconnect --episodes "$episodes" --seed $seed \
  $(warmup dqn)
compare train_dqn_supervised

# An experiment over every learner and agent (training, a stage evaluation, the final evaluation, the
# supervised cell): every cell's episodes and trajectories compared byte for byte, its summaries and the
# report's cells.csv without what measures time or names the binary.
{
  echo "name: identity"
  echo "description: seeded identity of experiment outputs"
  echo "train_seeds: [11]"  # a reporting seed: experiments refuse the tuning range
  printf 'eval_seed: 700001\ntrain_episodes: %s\neval_episodes: 3\neval_at: [2]\ncheckpoint_every: 2\n' "$episodes"
  echo "scenes: [{file: $scene, label: s}]"
  echo "agents:"
  for agent in $(kinds agent) $(kinds planner); do
    params=$(budget "$agent" | sed 's/--set agent.params.\([a-z_]*\)=\([0-9]*\)/\1: \2/')
    echo "  - {name: $agent, params: {${params}}}"
  done
  echo "  - {label: greedy_supervised, name: greedy, supervisor: rrtconnect}"
  for learner in $(common_learners); do
    params=$(warmup "$learner" | sed 's/--set agent.params.\([a-z_]*\)=\([0-9]*\)/\1: \2/' | paste -sd, -)
    echo "  - {name: $learner, params: {${params}}}"
  done
} >"$out/experiment.yaml"
for side in old new; do
  bin=$old
  [ $side = new ] && bin=$new
  rm -rf "${out:?}/$side/experiment"
  { "$bin" experiment "$out/experiment.yaml" --out "$out/$side/experiment" --jobs 1 --quiet &&
    "$bin" report "$out/$side/experiment"; } >"$out/$side/experiment.log" 2>&1 ||
    { echo "FAILED     experiment ($side): see $out/$side/experiment.log"; failed=1; }
done
python3 "$ROOT/scripts/compare-runs.py" "$out/old/experiment" "$out/new/experiment" || failed=1
exit $failed
