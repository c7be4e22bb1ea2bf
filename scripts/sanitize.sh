#!/usr/bin/env bash
# The AddressSanitizer + UndefinedBehaviorSanitizer build (issue 15, docs/testing.md "Sanitizers"):
# builds $ASAN_BUILD_DIR (default build-asan) with -fsanitize=address,undefined (g++, -O1, any finding
# aborts) and runs, each as a whole, the suites below against it. A report from either sanitizer (or a
# leak, LeakSanitizer being part of ASan) fails the script.
#   unit (config, noise, current, dynamics, environment, command line, input contract, plugins,
#   supervisor but its 200-episode safety test, episode view), collision (FCL and Bullet against the
#   brute-force reference), regression
#   (the golden episodes) and one short learner test (DHEA-MECD updates: test_dhea_update).
# Left out, for CI's time: the planners' time-bounded suite, the learning suites (minutes each even
# without a sanitizer), the experiment runner, Slurm, Python and the install test.
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
B="${ASAN_BUILD_DIR:-$ROOT/build-asan}"
JOBS="${JOBS:-$(nproc)}"
# SUITE or SUITE:GTEST_FILTER. The learner test is the update suite's two short tests (the other two
# train for tens of seconds without a sanitizer).
SUITES=(test_config test_noise test_current test_dynamics test_env test_cli test_input_contract test_plugins
  "test_supervisor:-Supervisor.NeitherTheAdversaryNorTheRandomAgentCollidesOrLeavesTheWorkspace"
  test_episode_view test_collision test_regression
  "test_dhea_update:DheaMecdUpdate/ActorInputs.ActorLearnsAStateDependentParameter/0:DheaMecdUpdate.NonFiniteLoss*")

bash "$ROOT/scripts/install-deps.sh" >/dev/null
cmake -S "$ROOT" -B "$B" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g1" \
  -DAUVLAB_SANITIZE=address,undefined -DAUVLAB_BUILD_BENCH=OFF -DAUVLAB_BUILD_PYTHON=OFF >/dev/null
# The suites, the binary and the plugins they load (gtest_discover_tests runs each suite once here).
cmake --build "$B" -j "$JOBS" --target "${SUITES[@]%%:*}" auvlab auvlab_plugin_ompl auvlab_plugin_collision_bullet

export ASAN_OPTIONS="detect_leaks=1:abort_on_error=1:strict_string_checks=1:detect_stack_use_after_return=1"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
export LSAN_OPTIONS="suppressions=$ROOT/tests/sanitizers/lsan.supp:print_suppressions=0"
export OPENBLAS_NUM_THREADS=1
failed=()
start=$(date +%s)
for entry in "${SUITES[@]}"; do
  s="${entry%%:*}"
  filter="*"
  [[ "$entry" == *:* ]] && filter="${entry#*:}"
  log="$B/sanitize-$s.log"
  # Every pattern of a filter must name a test: a renamed test would otherwise drop out unnoticed.
  missing=()
  IFS=: read -ra patterns <<<"${filter%%-*}"
  for p in "${patterns[@]}"; do
    # Not `list | grep -q`: under pipefail, grep leaving at its first match can SIGPIPE the listing.
    grep -q '^  ' < <(cd "$B" && "./tests/$s" --gtest_list_tests --gtest_filter="$p") || missing+=("$p")
  done
  if ((${#missing[@]})); then
    echo "sanitize: $s: the filter pattern(s) ${missing[*]} name no test"
    failed+=("$s")
    continue
  fi
  if (cd "$B" && "./tests/$s" --gtest_brief=1 --gtest_filter="$filter" >"$log" 2>&1); then
    echo "sanitize: $s: $(grep -o '[0-9]* tests\? from [0-9]* test suites\? ran' "$log" | head -1 || true), clean"
  else
    grep -m1 -A25 -E 'ERROR: (Address|Leak)Sanitizer|runtime error|FAILED' "$log" || tail -25 "$log"
    failed+=("$s")
  fi
done
echo "sanitize: ${#SUITES[@]} suites in $(($(date +%s) - start)) s; failed: ${failed[*]:-none}"
((${#failed[@]} == 0))
