#!/usr/bin/env bash
# clang-tidy, with the checks of .clang-tidy, on the C++ files changed since BASE (default: the commit
# in .ci/tidy-base; CI runs it so), using the build's compile commands (scripts/test.sh builds them).
# Lists every finding and exits 1 on any. Skipped, and listed: files without a compile command here
# (the fuzz harnesses build in build-fuzz with clang) and the LibTorch translation units (clang-tidy 14
# cannot parse LibTorch 1.13's headers against g++ 12's libstdc++; g++'s -Werror warnings cover them).
#   scripts/tidy.sh [BASE]
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$ROOT"
BUILD_DIR="${BUILD_DIR:-$ROOT/build}"
JOBS="${JOBS:-$(nproc)}"
base="${1:-$(tr -d '[:space:]' < .ci/tidy-base)}"
db="$BUILD_DIR/compile_commands.json"
[ -f "$db" ] || { echo "tidy: no $db (build first: scripts/test.sh)" >&2; exit 2; }
mapfile -t changed < <(git diff --name-only --diff-filter=d "$base" -- '*.cpp')
files=() skipped=()
for f in "${changed[@]}"; do
  entry=$(grep -F "\"file\": \"$ROOT/$f\"" -B3 "$db" || true)
  if [ -z "$entry" ] || grep -q 'torch/csrc/api/include' <<<"$entry"; then skipped+=("$f"); else files+=("$f"); fi
done
((${#skipped[@]})) && echo "tidy: skipped (no compile command, or LibTorch): ${skipped[*]}"
if ((${#files[@]} == 0)); then echo "tidy: no changed C++ files to check since $base"; exit 0; fi
start=$(date +%s)
# clang-tidy exits non-zero on a finding; the findings are its "warning:" / "error:" lines.
report=$(printf '%s\n' "${files[@]}" | xargs -P "$JOBS" -n 1 clang-tidy -p "$BUILD_DIR" --quiet \
  --extra-arg=-Wno-unknown-warning-option 2>&1 || true)
if grep -E 'warning:|error:' <<<"$report"; then
  echo "tidy: findings above (in ${#files[@]} files changed since $base)"
  exit 1
fi
echo "tidy: ${#files[@]} files changed since $base, clean ($(($(date +%s) - start)) s)"
