#!/usr/bin/env bash
# libFuzzer harnesses of auvlab's loaders (tests/fuzz/, docs/testing.md "Fuzzing"): scene YAML, --set
# values, meshes (OBJ, STL, PLY bytes through assimp), experiment files and checkpoint manifests.
#   scripts/fuzz.sh [--seconds N | --runs N] [--workers N] [HARNESS ...]
#                                    fuzz each harness (default: all, 60 s each; N workers on its corpus)
#   scripts/fuzz.sh --ci                                     replay the regressions, then a fixed smoke run
# Builds $FUZZ_BUILD_DIR (default build-fuzz) with clang: the core with ASan + UBSan and libFuzzer's
# coverage, the harnesses with libFuzzer's main. Before fuzzing, every input in
# tests/fuzz/regressions/HARNESS/ (earlier findings) is replayed and must run clean. Corpora grow in
# $FUZZ_BUILD_DIR/corpus/HARNESS (seeded from the shipped files and tests/fuzz/seeds/). A finding
# (crash, sanitizer report, an exception other than ConfigError, an input slower than 2 s, more than
# 2 GB, a leak) is saved to $FUZZ_BUILD_DIR/findings/HARNESS/ and the script exits 1; copy it into
# tests/fuzz/regressions/HARNESS/ with the fix. A timeout whose input, replayed in a process of its own,
# runs clean in under 2 s of CPU time (libFuzzer's -timeout is wall-clock, so a busy machine can cause
# it) is no finding: it is kept under findings/HARNESS/under-load/ and fuzzing goes on. The last line
# per harness gives the executions done, summed over its workers (--workers: that many libFuzzer
# processes on the one corpus, the --runs split between them, for a machine's cores).
# --ci is deterministic (seed 1, a fixed number of inputs per harness, about 15 s each on a CI core), so
# CI fails on a regression, never on the luck of a random seed; exploring is the long runs' job.
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
B="${FUZZ_BUILD_DIR:-$ROOT/build-fuzz}"
JOBS="${JOBS:-$(nproc)}"
ALL=(scene overrides mesh experiment checkpoint)
mode=time
amount=60
workers=1
harnesses=()
while (($#)); do
  case "$1" in
    --ci) mode=ci ;;
    --seconds) amount="$2"; shift ;;
    --runs) mode=runs; amount="$2"; shift ;;
    --workers) workers="$2"; shift ;;
    -h | --help) sed -n '2,20p' "$0"; exit 0 ;;
    *) harnesses+=("$1") ;;
  esac
  shift
done
((${#harnesses[@]})) || harnesses=("${ALL[@]}")
[[ "$workers" =~ ^[1-9][0-9]*$ ]] || { echo "fuzz.sh: --workers: '$workers' is not a positive count" >&2; exit 2; }

bash "$ROOT/scripts/install-deps.sh" >/dev/null
CC=clang CXX=clang++ cmake -S "$ROOT" -B "$B" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DAUVLAB_SANITIZE=address,undefined,fuzzer-no-link -DAUVLAB_BUILD_FUZZERS=ON -DAUVLAB_BUILD_TESTS=OFF \
  -DAUVLAB_BUILD_BENCH=OFF -DAUVLAB_BUILD_PYTHON=OFF >/dev/null
cmake --build "$B" -j "$JOBS" --target $(printf 'fuzz_%s ' "${harnesses[@]}")

max_len() {
  case "$1" in mesh) echo 65536 ;; scene) echo 16384 ;; overrides) echo 1024 ;; *) echo 8192 ;; esac
}
# Inputs per harness in --ci: about 15 s each on one core of the CI machine (measured 2026-12-17).
ci_runs() {
  case "$1" in mesh) echo 400 ;; overrides) echo 10000 ;; checkpoint) echo 30000 ;; *) echo 8000 ;; esac
}
seed() {
  local h="$1" corpus="$B/corpus/$1"
  mkdir -p "$corpus"
  case "$h" in
    scene) cp "$ROOT"/scenes/*.yaml "$ROOT"/scenes/common/*.yaml "$ROOT"/tests/fuzz/seeds/scene/* "$corpus/" ;;
    experiment) cp "$ROOT"/experiments/*.yaml "$corpus/" ;;
    *) cp "$ROOT/tests/fuzz/seeds/$h"/* "$corpus/" ;;
  esac
}

# The CPU seconds (user + system) that replaying INPUT takes in a process of its own, its output in LOG;
# fails if the replay does (a crash, a report, or 60 s of wall clock).
cpu_seconds() {
  local bin="$1" input="$2" log="$3" TIMEFORMAT='%U %S' times
  times=$({ time "$bin" -timeout=60 -rss_limit_mb=2048 "$input" >"$log" 2>&1; } 2>&1) || return 1
  awk '{ print $1 + $2 }' <<<"$times"
}

# One worker's fuzzing of harness H (its number W, its share of the budget): libFuzzer on the harness's
# corpus, restarted after each timeout under load. Writes "OUTCOME EXECUTIONS" to $B/result-H-W; its
# libFuzzer log is $B/fuzz-H-W.log. Workers of one harness share the corpus (libFuzzer reloads it).
fuzz_worker() {
  local h="$1" w="$2" left="$3" bin="$B/fuzz/fuzz_$1" log="$B/fuzz-$1-$2.log" total=0 outcome=busy
  local attempt limit status execs unit cpu t0
  t0=$(date +%s)
  for ((attempt = 1; attempt <= 50; ++attempt)); do  # a restart per timeout under load
    case "$mode" in
      time) limit="-max_total_time=$left" ;;
      runs) limit="-runs=$left" ;;
      ci) limit="-runs=$left -seed=$attempt" ;;
    esac
    status=0
    "$bin" "$B/corpus/$h" $limit -timeout=2 -rss_limit_mb=2048 -max_len="$(max_len "$h")" \
      -artifact_prefix="$B/findings/$h/" -print_final_stats=1 -close_fd_mask=3 >"$log" 2>&1 || status=$?
    execs=$(grep -o 'number_of_executed_units: [0-9]*' "$log" | grep -o '[0-9]*$' || echo 0)
    total=$((total + execs))
    if [ "$status" = 0 ]; then outcome=done; break; fi
    # libFuzzer stopped by SIGINT exits 72 after "run interrupted": the corpus is kept, a later run
    # continues it.
    if [ "$status" = 72 ] && grep -q 'libFuzzer: run interrupted' "$log"; then
      outcome=interrupted
      break
    fi
    # libFuzzer's -timeout is wall-clock: beside other work an input can pass it without being slow.
    # Such a timeout is replayed in a process of its own and judged by the CPU time it takes (which
    # other work does not inflate): under 2 s and clean, it is kept under findings/HARNESS/under-load/
    # and the run goes on with what is left of its budget.
    unit=$(grep -o 'Test unit written to .*' "$log" | tail -1 | sed 's/^Test unit written to //' || true)
    if grep -q 'SUMMARY: libFuzzer: timeout' "$log" && [ -f "$unit" ] &&
      cpu=$(cpu_seconds "$bin" "$unit" "$B/replay-timeout-$h-$w.log") && awk -v c="$cpu" 'BEGIN { exit !(c < 2) }'; then
      mkdir -p "$B/findings/$h/under-load"
      mv "$unit" "$B/findings/$h/under-load/"
      echo "fuzz: $h: worker $w: a timeout after $total inputs takes $cpu s of CPU alone (a busy machine, not a slow input); continuing"
      if [ "$mode" = time ]; then left=$((left - ($(date +%s) - t0))); t0=$(date +%s); else left=$((left - execs)); fi
      if ((left <= 0)); then outcome=done; break; fi
      continue
    fi
    outcome=finding
    break
  done
  echo "$outcome $total" >"$B/result-$h-$w"
}

# The outcome that decides a harness's line, of two workers' outcomes.
worst() {
  local o
  for o in finding busy interrupted done; do
    if [ "$1" = "$o" ] || [ "$2" = "$o" ]; then echo "$o"; return; fi
  done
}

export ASAN_OPTIONS="detect_leaks=1:abort_on_error=1:allocator_may_return_null=1"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
# Leaks inside third-party libraries that auvlab cannot mend, each with its reason (shared with sanitize.sh).
export LSAN_OPTIONS="suppressions=$ROOT/tests/sanitizers/lsan.supp:print_suppressions=0"
failed=0
for h in "${harnesses[@]}"; do
  bin="$B/fuzz/fuzz_$h"
  regressions=("$ROOT/tests/fuzz/regressions/$h"/*)
  if [ -e "${regressions[0]}" ]; then
    "$bin" -timeout=2 -rss_limit_mb=2048 "${regressions[@]}" >"$B/replay-$h.log" 2>&1 ||
      { tail -30 "$B/replay-$h.log"; echo "fuzz: $h: a regression input fails again"; failed=1; continue; }
    echo "fuzz: $h: ${#regressions[@]} regression inputs run clean"
  fi
  seed "$h"
  mkdir -p "$B/findings/$h"
  t0=$(date +%s)
  n="$workers"
  [ "$mode" = ci ] && n=1
  for ((w = 1; w <= n; ++w)); do
    case "$mode" in  # --seconds: each worker for the whole time; --runs: the inputs split between them
      time) share="$amount" ;;
      runs) share=$((amount / n + (w <= amount % n))) ;;
      ci) share="$(ci_runs "$h")" ;;
    esac
    fuzz_worker "$h" "$w" "$share" &
  done
  wait
  total=0 outcome=done
  for ((w = 1; w <= n; ++w)); do
    read -r o execs <"$B/result-$h-$w"
    total=$((total + execs))
    outcome=$(worst "$outcome" "$o")
  done
  # CI's smoke run is a fixed number of inputs; fewer means the script, not the harness, went wrong.
  if [ "$mode" = ci ] && [ "$outcome" = done ] && ((total < $(ci_runs "$h"))); then
    echo "fuzz: $h: --ci ran $total inputs of its $(ci_runs "$h")"
    failed=1
    continue
  fi
  case "$outcome" in
    done)
      echo "fuzz: $h: $total inputs in $(($(date +%s) - t0)) s, no finding ($(grep -c . <(ls "$B/corpus/$h")) in the corpus)" ;;
    interrupted)
      echo "fuzz: $h: interrupted after $total inputs in $(($(date +%s) - t0)) s, no finding"
      failed=1 ;;
    finding)
      for ((w = 1; w <= n; ++w)); do
        [ "$(cut -d' ' -f1 "$B/result-$h-$w")" = finding ] && tail -40 "$B/fuzz-$h-$w.log"
      done
      echo "fuzz: $h: FINDING after $total inputs, saved in $B/findings/$h/"
      failed=1 ;;
    busy)
      echo "fuzz: $h: 50 timeouts that run clean alone in one worker, after $total inputs: run it on a quieter machine"
      failed=1 ;;
  esac
done
exit $failed
