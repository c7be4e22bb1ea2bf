#!/usr/bin/env bash
# scripts/apply-tuned.py: a learner's entry takes its finished study's best values, an ablation keeps
# its switch and takes the rest from its learner's study, entries without a finished study and every
# comment stay as written, a second run changes nothing, --check tells a stale file from a current one.
set -euo pipefail
ROOT="$1"
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
study() {  # NAME COUNTED PARAMS
  mkdir -p "$work/studies/$1"
  echo "{\"trials\": 16, \"counts\": {\"counted\": $2}}" > "$work/studies/$1/study.json"
  printf '# auvlab tune study %s: best of 16 trials: trial 3 (sampled), objective 0.5\n- {label: %s, name: %s, params: %s}\n' \
    "$1" "$1" "$1" "$3" > "$work/studies/$1/best.yaml"
}
study dqn 16 "{lr: 0.0004, gamma: 0.97}"
study dhea_mecd 16 "{lr_actor: 0.0001, space_group: bearing}"
study sac 11 "{lr: 0.002}"
cat > "$work/grid.yaml" <<'YAML'
# header comment
name: grid
agents:
  # classical
  - {name: greedy}
  - {name: dqn}
  - {name: sac}
  - {label: dhea_flat, name: dhea_mecd, params: {encoder: flat}}
  - {label: dhea_supervised, name: dhea_mecd, supervisor: rrtconnect}
YAML
apply() { python3 "$ROOT/scripts/apply-tuned.py" "$work/grid.yaml" "$work/studies" "$@"; }
if apply --check > /dev/null; then echo "FAIL: --check passed a file the studies would change"; exit 1; fi
apply > "$work/log"
expect() { grep -qxF -- "$1" "$work/grid.yaml" || { cat "$work/grid.yaml"; echo "FAIL: no line: $1"; exit 1; }; }
expect "# header comment"
expect "  # classical"
expect "  - {name: greedy}"
expect "  - {name: dqn, params: {lr: 0.0004, gamma: 0.97}}"
expect "  - {name: sac}"
expect "  - {label: dhea_flat, name: dhea_mecd, params: {lr_actor: 0.0001, space_group: bearing, encoder: flat}}"
expect "  - {label: dhea_supervised, name: dhea_mecd, supervisor: rrtconnect, params: {lr_actor: 0.0001, space_group: bearing}}"
grep -q "sac: no finished study of sac" "$work/log" || { cat "$work/log"; echo "FAIL: the unfinished study is not named"; exit 1; }
cp "$work/grid.yaml" "$work/once.yaml"
apply > /dev/null
cmp -s "$work/grid.yaml" "$work/once.yaml" || { echo "FAIL: a second run changed the file"; exit 1; }
apply --check > /dev/null || { echo "FAIL: --check refused a current file"; exit 1; }
set +e
python3 "$ROOT/scripts/apply-tuned.py" "$work/nowhere.yaml" "$work/studies" > /dev/null 2>&1
[ $? -eq 2 ] || { echo "FAIL: a missing file is not exit 2"; exit 1; }
echo "apply-tuned: 5 checks passed"
