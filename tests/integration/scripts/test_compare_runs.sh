#!/usr/bin/env bash
# scripts/compare-runs.py, the check behind "behaviour unchanged": two experiments of one seeded file
# by one binary compare identical although their timings differ; one changed byte of one cell's
# episodes, a missing file and an extra file each make it exit 1, naming the file.
set -euo pipefail
ROOT="$1" BUILD="$2"
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cat > "$work/tiny.yaml" <<YAML
name: compare
description: two cells, a stage evaluation, the supervised cell
train_seeds: [11]
eval_seed: 700001
train_episodes: 2
eval_episodes: 2
eval_at: [1]
checkpoint_every: 1
scenes: [{file: $ROOT/scenes/learning_basic.yaml, label: basic}]
agents:
  - {name: greedy}
  - {name: dqn, params: {warmup_steps: 32}}
  - {label: greedy_supervised, name: greedy, supervisor: rrtconnect}
YAML
for side in a b; do
  "$BUILD/bin/auvlab" experiment "$work/tiny.yaml" --out "$work/$side" --jobs 1 --quiet > /dev/null
  "$BUILD/bin/auvlab" report "$work/$side" > /dev/null 2>&1
done
compare() { python3 "$ROOT/scripts/compare-runs.py" "$@"; }
compare "$work/a" "$work/b" > "$work/out" || { cat "$work/out"; echo "FAIL: one binary's reruns differ"; exit 1; }
grep -q "^identical  b: " "$work/out"
grep -q "wall_time_s" "$work/b/cells/basic/dqn/seed-11/train/summary.json"  # timings were there to ignore

cp -r "$work/b" "$work/c"
csv="$work/c/cells/basic/dqn/seed-11/train/episodes.csv"
python3 - "$csv" <<'PY'
import sys
p = sys.argv[1]
lines = open(p).read().split("\n")
fields = lines[1].split(",")
fields[1] = fields[1] + "1"  # one more digit of the first episode's return
lines[1] = ",".join(fields)
open(p, "w").write("\n".join(lines))
PY
if compare "$work/a" "$work/c" > "$work/out"; then cat "$work/out"; echo "FAIL: a changed return passed"; exit 1; fi
grep -q "^DIFFERENT  c/cells/basic/dqn/seed-11/train/episodes.csv" "$work/out" || { cat "$work/out"; exit 1; }

rm -rf "$work/c" && cp -r "$work/b" "$work/c"
rm "$work/c/cells/basic/greedy/seed-11/eval/episodes.csv"
if compare "$work/a" "$work/c" > "$work/out"; then echo "FAIL: a missing file passed"; exit 1; fi
grep -q "^MISSING    c/cells/basic/greedy/seed-11/eval/episodes.csv" "$work/out" || { cat "$work/out"; exit 1; }
if compare "$work/c" "$work/a" > "$work/out"; then echo "FAIL: an extra file passed"; exit 1; fi
grep -q "^EXTRA      a/cells/basic/greedy/seed-11/eval/episodes.csv" "$work/out" || { cat "$work/out"; exit 1; }

set +e
compare "$work/a" "$work/nowhere" > /dev/null 2>&1
[ $? -eq 2 ] || { echo "FAIL: a missing directory is not exit 2"; exit 1; }
echo "compare-runs: 5 checks passed"
