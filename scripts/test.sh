#!/usr/bin/env bash
# Installs what is missing, builds auvlab and runs every test through ctest.
# Extra arguments go to ctest (e.g. scripts/test.sh -L collision).
source "$(dirname "$0")/common.sh"
auvlab_build
cd "$BUILD_DIR"
ctest --output-on-failure -j "$JOBS" "$@"
