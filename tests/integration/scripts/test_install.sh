#!/usr/bin/env bash
# The installed package (issue 17): `cmake --install` of BUILD into a temporary prefix, then
#  - nothing installed names the source or the build folder, and only the public headers are there,
#    none of them including yaml-cpp, nor the package asking its users for it;
#  - examples/agent_plugin builds against it with find_package(auvlab) alone, is listed by the installed
#    `auvlab plugins` through AUVLAB_PLUGIN_PATH and completes episodes, from outside both trees, and its
#    collision-regression suite runs as its own ctest tests (auvlab_add_regression_suite) and holds;
#  - the same plugin built against headers with another ABI tag is refused (exit 2, naming the
#    library and both tags), and a broken library on the path is skipped with a warning while the
#    shipped plugins still load.
# usage: test_install.sh SOURCE_DIR BUILD_DIR
source "$(dirname "${BASH_SOURCE[0]}")/script_test.sh"
P="$WORK/prefix"
cmake --install "$BUILD" --prefix "$P" >/dev/null

hits=$(grep -rlF -e "$SRC" -e "$BUILD" "$P" || true)
[ -z "$hits" ] || fail "installed files name the source or build folder: $hits"
[ -f "$P/lib/cmake/auvlab/auvlabConfig.cmake" ] && [ -f "$P/lib/cmake/auvlab/auvlabConfigVersion.cmake" ] ||
  fail "no package config"
[ -f "$P/include/auvlab/plugin_api/registry.h" ] && [ -f "$P/include/auvlab/plugin_api/abi_tag.h" ] || fail "public headers missing"
[ ! -e "$P/include/auvlab/run" ] || fail "internal headers (run/) installed"
# yaml-cpp is the core's private dependency: no installed header includes it and the package does not
# ask its users for it (it is named only among the core's private runtime dependencies, as FCL is).
yaml=$(grep -rlE 'yaml-cpp|YAML::' "$P/include" || true)
[ -z "$yaml" ] || fail "installed headers need yaml-cpp: $yaml"
! grep -qE 'find_dependency\(yaml-cpp|INTERFACE_LINK_LIBRARIES.*yaml-cpp' "$P"/lib/cmake/auvlab/*.cmake ||
  fail "the package asks its users for yaml-cpp"
for f in bin/auvlab lib/libauvlab_core.so lib/auvlab/plugins/libauvlab_plugin_ompl.so \
  share/auvlab/scenes/default.yaml share/auvlab/meshes/rock_a.obj share/auvlab/experiments/demo.yaml \
  share/auvlab/report/auvlab_report.py share/auvlab/view/episode_view.html share/auvlab/view/episode_view.js; do
  [ -e "$P/$f" ] || fail "$f not installed"
done

cmake -S "$SRC/examples/agent_plugin" -B "$WORK/example" -G Ninja -DCMAKE_PREFIX_PATH="$P" >"$WORK/cfg.log" 2>&1 ||
  { cat "$WORK/cfg.log"; fail "the example does not configure against the installed package"; }
cmake --build "$WORK/example" >"$WORK/build.log" 2>&1 || { cat "$WORK/build.log"; fail "the example does not build"; }
! grep -qF "$SRC/core" "$WORK/example/build.ninja" || fail "the example was built with the source tree's headers"

cd "$WORK"
export AUVLAB_PLUGIN_PATH="$WORK/example"
listing=$("$P/bin/auvlab" plugins)  # captured: grep -q would end a pipe early (pipefail)
grep -q "^potential_field  \[agent\]  v1.0  $WORK/example/" <<<"$listing" || fail "potential_field not listed: $listing"
grep -q "^rrtconnect  \[planner\].*  $P/lib/auvlab/plugins/" <<<"$listing" || fail "the installed auvlab misses its own plugins"
"$P/bin/auvlab" run "$P/share/auvlab/scenes/tracking_dense.yaml" --agent potential_field --episodes 5 --seed 1 \
  --out "$WORK/run" --quiet >/dev/null || fail "potential_field episodes failed"
rows=$(($(wc -l <"$WORK/run/episodes.csv") - 1))
[ "$rows" -eq 5 ] || fail "5 episodes expected, episodes.csv holds $rows"

# Its collision-regression suite in its own ctest (auvlab_add_regression_suite from the package): a test
# per case, each passing against the committed record, with JUnit XML beside it.
ctest --test-dir "$WORK/example" --output-on-failure >"$WORK/ctest.log" 2>&1 || { cat "$WORK/ctest.log"; fail "the example's regression tests fail"; }
for case in pillars pillars-many; do
  grep -q "potential_field\.$case .*Passed" "$WORK/ctest.log" || fail "no passing ctest potential_field.$case: $(cat "$WORK/ctest.log")"
  grep -q '<testcase classname="potential_field"' "$WORK/example/potential_field.check/$case.xml" || fail "no JUnit XML of $case"
done

# Another ABI: the same plugin against a copy of the headers whose tag differs.
cp -a "$P" "$WORK/other"
sed -i 's/AUVLAB_ABI_HEADERS_SHA256 "[0-9a-f]*"/AUVLAB_ABI_HEADERS_SHA256 "0000000000000000"/' \
  "$WORK/other/include/auvlab/plugin_api/abi_tag.h"
cmake -S "$SRC/examples/agent_plugin" -B "$WORK/example-other" -G Ninja -DCMAKE_PREFIX_PATH="$WORK/other" >/dev/null 2>&1
cmake --build "$WORK/example-other" >/dev/null 2>&1 || fail "the example does not build against the copy"
set +e
out=$("$P/bin/auvlab" --plugin "$WORK/example-other/libauvlab_plugin_potential_field.so" plugins 2>&1)
rc=$?
set -e
[ "$rc" -eq 2 ] || fail "a plugin with another ABI tag: exit $rc, expected 2: $out"
grep -q "libauvlab_plugin_potential_field.so' was built against another auvlab" <<<"$out" || fail "no library named: $out"
grep -q "headers 0000000000000000" <<<"$out" || fail "the plugin's tag is not named: $out"
grep -q "this auvlab's is 'auvlab " <<<"$out" || fail "this auvlab's tag is not named: $out"

# A broken library on the search path: a warning naming it; the other plugins still load.
mkdir "$WORK/broken"
echo "not a library" >"$WORK/broken/libauvlab_plugin_garbage.so"
out=$(AUVLAB_PLUGIN_PATH="$WORK/broken:$WORK/example" "$P/bin/auvlab" plugins 2>&1) || fail "plugins failed: $out"
grep -q "skipping plugin library $WORK/broken/libauvlab_plugin_garbage.so" <<<"$out" || fail "no warning: $out"
grep -q "^potential_field  \[agent\]" <<<"$out" || fail "the good plugin did not load beside the broken one"
echo "install test: ok"
