"""The report's pages (tools/report/auvlab_report.py) on an experiment directory written by the test:
report.html holds every table of report.md, header and rows, cell for cell (read back with html.parser);
text from the records stays text in both pages; the figures it shows are files of the report; progress
goes to stderr while it works. Run by ctest (Python.Pytest) with the other Python tests; the page in a
browser is tests/integration/scripts/test_report_page.sh."""
import os
import subprocess
import sys

import report_pages

SCRIPT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "..", "tools", "report", "auvlab_report.py")


def report(root):
    """Runs the report script on ROOT; returns (report.md, report.html, stdout, stderr)."""
    done = subprocess.run([sys.executable, SCRIPT, str(root)], capture_output=True, text=True, check=True)
    pages = [open(os.path.join(root, "report", name)).read() for name in ("report.md", "report.html")]
    return pages[0], pages[1], done.stdout, done.stderr


def test_every_markdown_table_is_an_html_table_with_its_header_row_and_all_its_rows(tmp_path):
    cells = report_pages.synthetic_experiment(tmp_path)
    md, page, _, _ = report(tmp_path)
    tables = report_pages.assert_same_tables(md, page)
    # Rates; per seed, IQM over seeds, probability of improvement (2 scenes x success and collision), the
    # margin against the features; the paper's claims; the paired comparisons (the grid has the full
    # DHEA-MECD); cells; path lengths, long and in the paper's layout.
    assert len(tables) == 13
    cells_table = next(t for t in tables if t[0][:5] == ["scene", "agent", "seed", "training seed", "evaluation seed"]
                       and "train env steps" in t[0])
    assert len(cells_table) == 1 + cells
    assert not any("---" in text for t in report_pages.html_page(page).tables for row in t for _, text in row)


def test_text_from_the_records_that_reads_as_markup_stays_text_in_both_pages(tmp_path):
    description = "| a | b |\n|---|---|\n# not a heading\n![not](a figure) <script>alert(1)</script> & <!--"
    report_pages.synthetic_experiment(tmp_path, name="<b>bold</b> | name", description=description,
                                      scenes={"f|9<i>": 9, "f36&amp;": 36})
    md, page, _, _ = report(tmp_path)
    tables = report_pages.assert_same_tables(md, page)
    assert [row[0] for row in tables[0][1:]] == ["f|9<i>"] * 3 + ["f36&amp;"] * 3
    parsed = report_pages.html_page(page)
    assert "script" not in parsed.tags and "b" not in parsed.tags and "i" not in parsed.tags
    assert parsed.tags.count("table") == 13 and parsed.tags.count("h1") == 1
    assert "<h1>Report: &lt;b&gt;bold&lt;/b&gt; | name</h1>" in page


def test_every_figure_the_page_shows_is_a_file_of_the_report(tmp_path):
    report_pages.synthetic_experiment(tmp_path)
    _, page, _, _ = report(tmp_path)
    images = report_pages.html_page(page).images
    assert "rates.png" in images and "convergence.png" in images
    for src in images:
        assert os.path.getsize(os.path.join(tmp_path, "report", src)) > 1000, src


def test_the_report_says_what_it_reads_and_draws_on_stderr_and_only_its_result_on_stdout(tmp_path):
    cells = report_pages.synthetic_experiment(tmp_path)
    _, _, out, err = report(tmp_path)
    assert out == f"wrote {tmp_path}/report/report.md, report.html, cells.csv and 4 figures\n"
    lines = err.splitlines()
    assert all(line.startswith("report: ") for line in lines), err
    assert lines[0] == f"report: read 1/{cells} cells" and f"report: read {cells}/{cells} cells" in lines
    drawing = [line for line in lines if line.startswith("report: drawing figure ")]
    assert [line.split(":")[1] for line in drawing] == [f" drawing figure {i}/4" for i in range(1, 5)]
    assert lines.index(f"report: read {cells}/{cells} cells") < lines.index(drawing[0])


def test_an_evaluation_still_running_is_not_a_result_and_does_not_stop_the_report(tmp_path):
    # Every cell of f36 has its evaluation's rows but no summary.json yet (running, or cut off by a time
    # limit): the report leaves them out instead of failing on a scene without its feature count.
    report_pages.synthetic_experiment(tmp_path)
    for agent in report_pages.AGENTS:
        for seed in (1, 2):
            os.remove(os.path.join(tmp_path, f"cells/f36/{agent}/seed-{seed}/eval/summary.json"))
    md, page, _, _ = report(tmp_path)
    rates = report_pages.assert_same_tables(md, page)[0]
    assert [row[0] for row in rates[1:]] == ["f9"] * 3
