#!/usr/bin/env bash
# A learning curve in stages: train a learner to STAGE, 2xSTAGE, ... EPISODES episodes (resuming each
# time), with a 50-episode greedy evaluation on fixed episodes (the tuning evaluation seed 990001)
# after each stage, so that curves of different runs are evaluated on the same episodes. A probe: SEED
# must be a tuning seed (900000-999999, core/app/include/auvlab/app/seed_roles.h), so that nothing probed
# here is ever a reported grid's training or evaluation episodes; a grid's own learning curves come from
# its `eval_at` stages (docs/experiments.md). Resumable: rerun the same command after an interruption
# and finished stages are skipped. Keep OUT outside the work tree.
#
#   scripts/learning-curve.sh OUT SCENE AGENT EPISODES STAGE SEED [--set KEY=VALUE ...]
#   e.g. scripts/learning-curve.sh ../runs/m9_s1 scenes/tracking_9d.yaml mpdqn 400 200 900001 \
#            --set sensing.target_range_m=60
#
# Writes OUT/train/ (the training run), OUT/evalN/ (the evaluation after N episodes), OUT/*.log.
# AUVLAB (default build/bin/auvlab) names the binary: a copy of a build keeps a long run independent
# of later rebuilds.
set -euo pipefail
[ $# -ge 6 ] || { sed -n 2,16p "$0"; exit 2; }
out=$1 scene=$2 agent=$3 episodes=$4 stage=$5 seed=$6
shift 6
if ! [[ "$seed" =~ ^[0-9]+$ ]] || ((seed < 900000 || seed > 999999)); then
  echo "learning-curve.sh: SEED $seed is not a tuning seed (900000-999999): probes never use a reported grid's seeds" >&2
  exit 2
fi
ROOT="$(cd "$(dirname "$0")/.." && pwd)"
AUVLAB="${AUVLAB:-$ROOT/build/bin/auvlab}"
export OPENBLAS_NUM_THREADS=1 OMP_NUM_THREADS=1
mkdir -p "$out"
for n in $(seq "$stage" "$stage" "$episodes"); do
  [ -f "$out/eval$n/summary.json" ] && continue
  resume=()
  [ -d "$out/train/checkpoints" ] && resume=(--resume)
  "$AUVLAB" train "$scene" --agent "$agent" --episodes "$n" --seed "$seed" --out "$out/train" \
    --checkpoint-every 25 "${resume[@]}" "$@" >>"$out/train.log" 2>&1
  "$AUVLAB" run "$scene" --agent "$agent" --checkpoint "$out/train/checkpoints" --episodes 50 --seed 990001 \
    --out "$out/eval$n" --no-trajectories --overwrite "$@" >"$out/eval$n.log" 2>&1
  echo "$out: $n episodes: $(grep -o '"success_rate": [0-9.]*' "$out/eval$n/summary.json")"
done
