#!/usr/bin/env bash
# The dependency audit refuses what a fresh machine would lack: a build that used a file from no
# Debian package fails with the file named, and the same build without it passes.
set -euo pipefail
ROOT="$1"
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
mkdir -p "$work/build"
touch "$work/build/build.ninja"
echo "fake library" > "$work/libhand_installed.so"
audit() { /usr/bin/python3 "$ROOT/scripts/audit-deps.py" --build-dir "$work/build" --skip headers,ldd,python,tools; }

# A cache that names only packaged files (cmake's own module, from the cmake-data package) passes.
echo "CMAKE_ROOT:INTERNAL=/usr/share/cmake-3.25/Modules/FindOpenCL.cmake" > "$work/build/CMakeCache.txt"
audit > "$work/out" || { cat "$work/out"; echo "FAIL: a packaged file was refused"; exit 1; }

# A library installed by hand (owned by no package) fails, named.
echo "HAND_LIBRARY:FILEPATH=$work/libhand_installed.so" >> "$work/build/CMakeCache.txt"
if audit > "$work/out"; then cat "$work/out"; echo "FAIL: a file from no package passed"; exit 1; fi
grep -q "$work/libhand_installed.so: belongs to no Debian package" "$work/out" || { cat "$work/out"; exit 1; }

# Bad usage is exit 2.
set +e
/usr/bin/python3 "$ROOT/scripts/audit-deps.py" --build-dir "$work/nowhere" > /dev/null 2>&1
[ $? -eq 2 ] || { echo "FAIL: a missing build directory is not exit 2"; exit 1; }
echo "audit-deps: 3 checks passed"
