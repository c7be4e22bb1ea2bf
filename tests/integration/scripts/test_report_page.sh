#!/usr/bin/env bash
# `auvlab report`'s page (issue 39): a two-agent experiment on tracking_dense (greedy and random, one
# seed, two short evaluation episodes each) is reported; report.html holds every table of report.md with
# its header row and all its rows, cell for cell (html.parser), and every figure it shows is a file of
# the report; headless Chromium's screenshot of the page shows the tables row by row (one border line
# per row, the header's shading once per table) and the figures (coloured pixels); the report said on
# stderr what it read and drew, and printed only its result on stdout.
# usage: test_report_page.sh SOURCE_DIR BUILD_DIR
source "$(dirname "${BASH_SOURCE[0]}")/script_test.sh"
AUVLAB="$BUILD/bin/auvlab"
cat >"$WORK/page.yaml" <<EOF
name: page
description: greedy and random on the dense field, two short episodes each
seeds: [1]
train_episodes: 1
eval_episodes: 2
scenes:
  - {file: $SRC/scenes/tracking_dense.yaml, label: dense, set: {episode.max_steps: 60}}
agents:
  - {name: greedy}
  - {name: random}
EOF
"$AUVLAB" experiment "$WORK/page.yaml" --out "$WORK/exp" --jobs 1 >"$WORK/experiment.log" 2>&1 ||
  { tail -20 "$WORK/experiment.log"; fail "the experiment failed"; }
"$AUVLAB" report "$WORK/exp" >"$WORK/report.out" 2>"$WORK/report.err" ||
  { cat "$WORK/report.err"; fail "the report failed"; }
REPORT="$WORK/exp/report"

# Progress on stderr, the result alone on stdout.
grep -qx "report: read 2/2 cells" "$WORK/report.err" || fail "no cells progress: $(cat "$WORK/report.err")"
grep -qx "report: drawing figure 6/6: trajectories3d_dense_random" "$WORK/report.err" ||
  fail "no figure progress: $(cat "$WORK/report.err")"
[ "$(wc -l <"$WORK/report.out")" -eq 1 ] && grep -q "^wrote " "$WORK/report.out" ||
  fail "stdout is not the result alone: $(cat "$WORK/report.out")"

# Chromium's sandbox needs user namespaces that containers and root lack; the page is local and trusted.
timeout 120 chromium --headless --no-sandbox --hide-scrollbars --force-device-scale-factor=1 \
  --window-size=1280,3000 --virtual-time-budget=5000 --screenshot="$WORK/page.png" \
  "file://$REPORT/report.html" >"$WORK/chromium.log" 2>&1 || { tail -20 "$WORK/chromium.log"; fail "chromium failed"; }

PYTHONPATH="$SRC/tests/integration/python" /usr/bin/python3 - "$REPORT" "$WORK/page.png" <<'PY'
import os, sys
import matplotlib.image
import numpy as np
import report_pages

report, shot = sys.argv[1], sys.argv[2]
md = open(os.path.join(report, "report.md")).read()
page = open(os.path.join(report, "report.html")).read()
tables = report_pages.assert_same_tables(md, page)
images = report_pages.html_page(page).images
missing = [src for src in images if not os.path.isfile(os.path.join(report, src))]
assert len(images) == 6 and not missing, f"figures {images}, missing {missing}"

rgb = (np.asarray(matplotlib.image.imread(shot))[:, :, :3] * 255).round().astype(int)


def rows_with_run(colour, length):
    """Pixel rows holding a horizontal run of at least LENGTH pixels of COLOUR."""
    hit = np.all(rgb == colour, axis=2)
    found = []
    for y, row in enumerate(hit):
        edges = np.flatnonzero(np.diff(np.concatenate([[0], row.astype(int), [0]])))
        if len(edges) and (edges[1::2] - edges[::2]).max() >= length:
            found.append(y)
    return found


def rows_with(colour, count):
    """Pixel rows holding at least COUNT pixels of COLOUR."""
    return list(np.flatnonzero(np.all(rgb == colour, axis=2).sum(axis=1) >= count))


def bands(rows):
    """Runs of consecutive pixel rows."""
    return sum(1 for i, y in enumerate(rows) if i == 0 or rows[i - 1] != y - 1)


borders = bands(rows_with_run((136, 136, 136), 200))  # th, td { border: 1px solid #888 }, collapsed
headers = bands(rows_with((232, 238, 244), 200))      # th { background: #e8eef4 }
expected = sum(len(t) + 1 for t in tables)            # a line above every row and below the last
coloured = float(np.mean(rgb.max(axis=2) - rgb.min(axis=2) > 60))
drawn = float(np.mean(np.any(rgb != 255, axis=2)))
print(f"report page: {len(tables)} tables, {borders} border lines (of {expected}), {headers} header bands, "
      f"{drawn:.3f} drawn, {coloured:.3f} coloured")
problems = []
if borders < expected:
    problems.append(f"{borders} table border lines on screen for the {expected} of the tables' rows")
if headers != len(tables):
    problems.append(f"{headers} shaded header rows on screen for {len(tables)} tables")
if drawn < 0.05 or coloured < 0.01:
    problems.append(f"the page looks blank or without its figures ({drawn:.3f} drawn, {coloured:.3f} coloured)")
if problems:
    sys.exit("FAIL: " + "; ".join(problems))
PY
echo "ok"
