#!/usr/bin/env bash
# `auvlab view` (issue 17): a greedy episode on tracking_dense (moving obstacles) becomes one HTML page
# that references nothing outside itself; headless Chromium (software WebGL) opens it from a file:// URL
# with the page's #selftest, which reports the canvas statistics and the vehicle's screen position at the
# first and the last slider position. Asserted: no error reached the console, the canvas is drawn (not
# one colour), and moving the slider moved the vehicle on screen and changed the picture. The scene's
# name is hostile (issue 39): it would end the data's script element, or hide the viewer script behind
# "<!--<script>", were the page's JSON not escaped; the page's data parses back to the same name, which
# the viewer shows as its title.
# usage: test_view.sh SOURCE_DIR BUILD_DIR
source "$(dirname "${BASH_SOURCE[0]}")/script_test.sh"
AUVLAB="$BUILD/bin/auvlab"
NAME="</script><!--<script> & \"q\" \\ </SCRIPT > $(printf '\xe2\x80\xa8') end"
printf "include: [%s]\nname: '%s'\n" "$SRC/scenes/tracking_dense.yaml" "$NAME" >"$WORK/hostile.yaml"
"$AUVLAB" run "$WORK/hostile.yaml" --agent greedy --episodes 1 --seed 7 --out "$WORK/run" --quiet >/dev/null
"$AUVLAB" view "$WORK/run" --episode 0 --out "$WORK/page.html"

# Self-contained: no external script, stylesheet or image.
if grep -Eo '<(script|link|img)[^>]*(src|href)=' "$WORK/page.html" | head -1 | grep -q .; then
  fail "the page loads something from outside itself"
fi

# Chromium's sandbox needs user namespaces that containers and root lack; the page is local and trusted.
timeout 120 chromium --headless --no-sandbox --use-angle=swiftshader --enable-unsafe-swiftshader \
  --window-size=1000,700 --enable-logging=stderr --v=0 --virtual-time-budget=10000 \
  --dump-dom "file://$WORK/page.html#selftest" >"$WORK/dom.html" 2>"$WORK/chromium.log" ||
  { tail -20 "$WORK/chromium.log"; fail "chromium failed"; }
uncaught=$(grep 'CONSOLE' "$WORK/chromium.log" | grep -i 'uncaught\|error' || true)
[ -z "$uncaught" ] || fail "console errors: $uncaught"

/usr/bin/python3 - "$WORK/dom.html" "$WORK/page.html" "$NAME" <<'PY'
import html, json, re, sys
dom, page, name = open(sys.argv[1]).read(), open(sys.argv[2]).read(), sys.argv[3]
opening = '<script type="application/json" id="episode-data">'
data = page[page.index(opening) + len(opening):]
data = json.loads(data[:data.index("</script>")])
if data["scene"] != name:
    sys.exit(f"FAIL: the page's data names the scene {data['scene']!r}, not {name!r}")
title = re.search(r'<div id="title">([^<]*)</div>', dom)
if not title or not html.unescape(title.group(1)).startswith(name + " / greedy"):
    sys.exit(f"FAIL: the viewer's title is {title and html.unescape(title.group(1))!r}, not the scene's name")
m = re.search(r'<pre id="selftest">([^<]*)</pre>', dom)
if not m or not m.group(1):
    sys.exit("FAIL: the page's self-test did not run (a script error before it?)")
r = json.loads(html.unescape(m.group(1)))
print("selftest:", r)
problems = []
if r["errors"]:
    problems.append(f"errors reported in the page: {r['errors']}")
if r["drawn_fraction"] < 0.05 or r["colours"] < 50:
    problems.append(f"the canvas looks blank ({r['drawn_fraction']:.3f} drawn, {r['colours']} colours)")
if r["frames"] < 10:
    problems.append(f"only {r['frames']} frames")
if r["vehicle_moved_px"] < 5:
    problems.append(f"the slider moved the vehicle by {r['vehicle_moved_px']:.1f} px only")
if r["changed_pixels"] < 100:
    problems.append(f"the slider changed {r['changed_pixels']} pixels only")
if problems:
    sys.exit("FAIL: " + "; ".join(problems))
PY

# The same page of an episode stepped from Python (auvlab.Env with render_mode "human", issue 43), where
# the module is built: it loads without a console error, holds the start and one frame per step, and
# the slider moves the vehicle.
if compgen -G "$BUILD/python/auvlab/_auvlab*.so" >/dev/null; then
  steps=$(PYTHONPATH="$BUILD/python" /usr/bin/python3 - "$SRC/scenes/tracking_dense.yaml" "$WORK/python.html" <<'PY'
import sys
import auvlab
env = auvlab.Env(sys.argv[1], render_mode="human", render_path=sys.argv[2])
record = auvlab.run_episode(env, auvlab.Agent("greedy", env), 7, 0)
env.render()
print(record["steps"])
PY
  )
  [ -s "$WORK/python.html" ] || fail "render() wrote no page"
  timeout 120 chromium --headless --no-sandbox --use-angle=swiftshader --enable-unsafe-swiftshader \
    --window-size=1000,700 --enable-logging=stderr --v=0 --virtual-time-budget=10000 \
    --dump-dom "file://$WORK/python.html#selftest" >"$WORK/python-dom.html" 2>"$WORK/python-chromium.log" ||
    { tail -20 "$WORK/python-chromium.log"; fail "chromium failed on the Python page"; }
  uncaught=$(grep 'CONSOLE' "$WORK/python-chromium.log" | grep -i 'uncaught\|error' || true)
  [ -z "$uncaught" ] || fail "console errors on the Python page: $uncaught"
  /usr/bin/python3 - "$WORK/python-dom.html" "$steps" <<'PY' || fail "the Python page"
import html, json, re, sys
m = re.search(r'<pre id="selftest">([^<]*)</pre>', open(sys.argv[1]).read())
if not m or not m.group(1):
    sys.exit("FAIL: the Python page's self-test did not run")
r = json.loads(html.unescape(m.group(1)))
print("python page selftest:", r)
if r["errors"] or r["frames"] != int(sys.argv[2]) + 1 or r["vehicle_moved_px"] < 5:
    sys.exit(f"FAIL: errors {r['errors']}, {r['frames']} frames for {sys.argv[2]} steps, "
             f"vehicle moved {r['vehicle_moved_px']:.1f} px")
PY
fi

# Bad input: not a run directory, an episode the run does not hold (exit 2, naming the file).
set +e
out=$("$AUVLAB" view "$WORK/nothing" 2>&1); rc=$?
[ $rc -eq 2 ] && grep -q "config.yaml" <<<"$out" || fail "a missing run directory: exit $rc, '$out'"
out=$("$AUVLAB" view "$WORK/run" --episode 5 2>&1); rc=$?
[ $rc -eq 2 ] && grep -q "episodes.csv" <<<"$out" || fail "a missing episode: exit $rc, '$out'"
echo "ok"
