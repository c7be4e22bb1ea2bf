#!/usr/bin/env bash
# Installs what is missing, builds auvlab and runs the main job: experiments/demo.yaml on the shipped
# default scene (DHEA-MECD trained briefly, greedy, an OMPL tracker), then the report with its figures.
# Results go to runs/demo (or $1); rerunning continues an interrupted demo. About 5-10 minutes on 2 cores.
source "$(dirname "$0")/common.sh"
auvlab_build
OUT="${1:-$ROOT/runs/demo}"
AUVLAB="$BUILD_DIR/bin/auvlab"
"$AUVLAB" validate "$ROOT"/scenes/*.yaml
"$AUVLAB" experiment "$ROOT/experiments/demo.yaml" --out "$OUT" --jobs "$(nproc)"
"$AUVLAB" report "$OUT"
echo
sed -n '/^## Cells/,/^## Trajectory length/p' "$OUT/report/report.md" | head -n -1
echo "report: $OUT/report/report.md (and report.html, figures beside it)"
