#!/usr/bin/env bash
# Safety of the fallback supervisor for any policy: seeded episodes of each agent with the supervisor on,
# on every shipped tracking scene, and a Markdown table of collisions and boundary exits (counts),
# success, and intervention rate. Each run is a run directory under OUT; a finished one is kept, so a
# rerun continues where a stop left off (an unfinished one is resumed with --resume).
#
#   scripts/supervisor-safety.sh OUT [EPISODES_36D] [EPISODES_OTHER]      (defaults 1000 and 300)
#
# Agents: random, greedy, adversary (full speed at the nearest obstacle or wall) and, where a trained
# learner checkpoint is given for the scene's feature preset, that learner:
#   LEARNER_9D=DIR LEARNER_36D=DIR  (a `checkpoints/` folder of `auvlab train`; the agent in
#   LEARNER_AGENT_9D / _36D, default mpdqn / dhea_mecd; its training's --set options in LEARNER_ARGS_*)
set -euo pipefail
ROOT="$(cd "$(dirname "$0")/.." && pwd)"
AUVLAB="${AUVLAB:-$ROOT/build/bin/auvlab}"
OUT="${1:?usage: supervisor-safety.sh OUT [EPISODES_36D] [EPISODES_OTHER]}"
N36="${2:-1000}" NOTHER="${3:-300}"
mkdir -p "$OUT"

run() {  # scene agent episodes [checkpoint [extra arguments]]
  local scene="$1" agent="$2" n="$3" ckpt="${4:-}" extra="${5:-}" dir="$OUT/$1-$2"
  [ -f "$dir/summary.json" ] && return 0
  local args=(run "$ROOT/scenes/$scene.yaml" --agent "$agent" --supervisor rrtconnect --episodes "$n"
              --seed 1 --no-trajectories --quiet --out "$dir")
  [ -n "$ckpt" ] && args+=(--checkpoint "$ckpt")
  # shellcheck disable=SC2206  # the extra arguments are words
  [ -n "$extra" ] && args+=($extra)
  if [ -f "$dir/episodes.csv" ]; then args+=(--resume); fi
  "$AUVLAB" "${args[@]}" > "$dir.log" 2>&1 || { echo "failed: $scene $agent (see $dir.log)" >&2; return 1; }
}

for scene in tracking_36d tracking_9d tracking_18d tracking_27d tracking_dense; do
  n=$NOTHER; [ "$scene" = tracking_36d ] && n=$N36
  for agent in random greedy adversary; do run "$scene" "$agent" "$n"; done
  case "$scene" in
    tracking_9d)
      if [ -n "${LEARNER_9D:-}" ]; then
        run "$scene" "${LEARNER_AGENT_9D:-mpdqn}" "$n" "$LEARNER_9D" "${LEARNER_ARGS_9D:-}"
      fi ;;
    tracking_36d | tracking_dense)
      if [ -n "${LEARNER_36D:-}" ]; then
        run "$scene" "${LEARNER_AGENT_36D:-dhea_mecd}" "$n" "$LEARNER_36D" "${LEARNER_ARGS_36D:-}"
      fi ;;
  esac
done

echo "| scene | agent | episodes | collisions | boundary exits | success | steps overridden |"
echo "|---|---|---|---|---|---|---|"
for dir in "$OUT"/*/; do
  [ -f "$dir/summary.json" ] || continue
  /usr/bin/python3 - "$dir" <<'EOF'
import csv, json, sys
d = sys.argv[1]
s = json.load(open(d + "/summary.json"))
rows = list(csv.DictReader(open(d + "/episodes.csv")))
col = sum(int(r["collision"]) for r in rows)
oob = sum(int(r["out_of_bounds"]) for r in rows)
print(f"| {s['scene']} | {s['agent']} | {len(rows)} | {col} | {oob} | {100 * s['success_rate']:.1f}% |"
      f" {100 * s['intervention_rate']:.2f}% |")
EOF
done
