#!/usr/bin/env bash
# Installs auvlab's build and test dependencies from Debian 12 packages. Idempotent: packages that are
# already installed are skipped, and apt-get runs only when something is missing.
# `install-deps.sh --list` prints the package names and installs nothing (scripts/audit-deps.py reads it).
set -euo pipefail

PACKAGES=(
  build-essential cmake ninja-build ccache git
  libbullet-dev libfcl-dev libccd-dev libompl-dev libeigen3-dev libassimp-dev libtorch-dev
  libgtest-dev libgmock-dev libbenchmark-dev libyaml-cpp-dev libcli11-dev libspdlog-dev nlohmann-json3-dev
  libopenblas0-pthread
  # oneDNN's header and CMake config: the learners' GEMMs call it (docs/dependencies.md).
  libdnnl-dev
  # libdnnl-dev's CMake config requires OpenCL (Debian builds oneDNN with an OpenCL GPU runtime) but the
  # package only Recommends this one, which --no-install-recommends skips (issue 11).
  ocl-icd-opencl-dev
  # OMPL 1.5.2's CMake config names these boost libraries (see docs/dependencies.md).
  libboost-serialization-dev libboost-filesystem-dev libboost-system-dev
  # OMPL's ompl_benchmark_statistics reads `auvlab bench-planners` logs (the format test uses it).
  ompl-demos
  # Report figures (issue 5) are drawn by matplotlib, called by `auvlab report`.
  python3-matplotlib python3-numpy
  # `auvlab experiment --backend slurm` is tested against a real single-node Slurm (issue 16,
  # scripts/slurm-local.sh): the controller, the node daemon, the client commands and munge's auth.
  slurm-wlm munge
  # The Python module (python/, issue 17): pybind11's headers and CMake config; its tests run on pytest.
  pybind11-dev python3-dev python3-pytest
  # `auvlab tune` (issue 38, tools/tune/auvlab_tune.py) searches a learner's declared parameters with
  # Optuna 3.1: the TPE sampler, the median pruner and the journal storage a study resumes from.
  python3-optuna
  # The benchmarks' Python yardsticks (scripts/bench.sh, issue 41): the DHEA-MECD networks in Python
  # PyTorch (bench/peer/dhea_mecd_peer.py) and a DQN loop as a user would write it over auvlab.Env
  # (bench/peer/dqn_loop.py), and the CleanRL-style example (examples/python/cleanrl_dqn.py, tested).
  # Debian's PyTorch 1.13, the same release as libtorch-dev.
  python3-torch
  # `auvlab view` copies three.js into its self-contained 3-D replay page (issue 17); the page's test
  # loads it in headless Chromium.
  libjs-three chromium
  # The libFuzzer harnesses (scripts/fuzz.sh, issue 15): clang with libFuzzer and the sanitizer runtimes.
  clang libclang-rt-14-dev
  # CI checks that the C++ sources are formatted (scripts/check-format.sh, .clang-format) and runs
  # clang-tidy on the files a change touches (scripts/tidy.sh, .clang-tidy).
  clang-format clang-tidy
)

if [ "${1:-}" = "--list" ]; then
  printf '%s\n' "${PACKAGES[@]}"
  exit 0
fi

missing=()
for p in "${PACKAGES[@]}"; do
  [[ "$(dpkg-query -W -f='${Status}' "$p" 2>/dev/null)" == "install ok installed" ]] || missing+=("$p")
done

if ((${#missing[@]} == 0)); then
  echo "install-deps: all ${#PACKAGES[@]} packages present"
  exit 0
fi

echo "install-deps: installing ${missing[*]}"
SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -q
$SUDO apt-get install -y -q --no-install-recommends "${missing[@]}"
