#!/usr/bin/env bash
# Seeded outputs of two auvlab binaries, compared byte for byte: for every learner `auvlab plugins`
# lists, a short seeded `auvlab train` (with a warm-up short enough that updates happen), then `auvlab
# run` of its checkpoint; for every built-in agent and planner tracker a seeded `auvlab run`; and the
# supervisor once over an agent and once over a learner in training. Each run's episodes.csv of NEW is
# compared with OLD's (`cmp`); a summary line per run, and exit 1 when any differ.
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
scene=${4:-$ROOT/scenes/learning_basic.yaml}
episodes=${5:-6}
export OPENBLAS_NUM_THREADS=1 OMP_NUM_THREADS=1
seed=900123

kinds() { "$new" plugins | awk -v k="[$1]" '$2 == k {print $1}'; }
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
  if ! "$old" plugins | awk -v k="[learner]" '$2 == k {print $1}' | grep -qx "$learner"; then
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
for agent in $(kinds agent) $(kinds planner); do
  both "run_$agent" run "$scene" --agent "$agent" --episodes "$episodes" --seed $seed --no-trajectories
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
exit $failed
