#!/usr/bin/env bash
# Installs what is missing, builds auvlab and runs the main job on the shipped default experiment
# (scenes/default.yaml). Results go to runs/demo (or $1).
source "$(dirname "$0")/common.sh"
auvlab_build
OUT="${1:-$ROOT/runs/demo}"
AUVLAB="$BUILD_DIR/bin/auvlab"
"$AUVLAB" validate "$ROOT"/scenes/*.yaml
"$AUVLAB" run "$ROOT/scenes/default.yaml" --agent greedy --episodes 20 --seed 1 --overwrite --out "$OUT/greedy"
"$AUVLAB" run "$ROOT/scenes/default.yaml" --agent greedy --supervisor rrtconnect --episodes 20 --seed 1 --overwrite \
  --out "$OUT/greedy-supervised"
"$AUVLAB" run "$ROOT/scenes/default.yaml" --agent random --episodes 20 --seed 1 --overwrite --out "$OUT/random"
echo
echo "summaries:"
for agent in greedy greedy-supervised random; do echo "== $agent"; cat "$OUT/$agent/summary.json"; done
