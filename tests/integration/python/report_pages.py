"""Shared by the report page tests (test_report_html.py, tests/integration/scripts/test_report_page.sh): a small
experiment directory as `auvlab experiment` writes it, and the tables of report.md and report.html read
back (the Markdown by its pipes, the HTML with html.parser) so that the two can be compared."""
import html.parser
import json
import os
import re

EPISODE_HEADER = "episode,return,steps,success,collision,out_of_bounds,targets_captured,path_length_m,termination"


def write(path, text):
    os.makedirs(os.path.dirname(path), exist_ok=True)
    with open(path, "w") as f:
        f.write(text)


def episodes_csv(path, outcomes):
    """OUTCOMES: one of "success", "collision", "out_of_bounds" per episode."""
    lines = [EPISODE_HEADER]
    for i, o in enumerate(outcomes):
        flags = [int(o == k) for k in ("success", "collision", "out_of_bounds")]
        lines.append(f"{i},{10.5 - i:.6f},{100 + i},{flags[0]},{flags[1]},{flags[2]},{3 * flags[0]},"
                     f"{220 + 40 * i:.3f},{o}")
    write(path, "\n".join(lines) + "\n")


def summary_json(path, outcomes, dim):
    n = len(outcomes)
    write(path, json.dumps({"observation_dim": dim, "episodes": n, "wall_time_s": 1.5, "mean_return": 4.0,
                            "mean_path_length_m": 250.0,
                            **{f"{k}_rate": outcomes.count(k) / n for k in ("success", "collision", "out_of_bounds")}}))


# Scene label -> observation features; agent label -> (agent name, parameters, learner).
SCENES = {"f9": 9, "f36": 36}
AGENTS = {"dhea_mecd": ("dhea_mecd", {}, True), "dhea_flat": ("dhea_mecd", {"encoder": "flat"}, True),
          "greedy": ("greedy", {}, False)}
OUTCOMES = ["success", "collision", "success", "out_of_bounds", "success"]


def synthetic_experiment(root, name="synthetic", description="a grid written by the test", scenes=SCENES):
    """An experiment directory of 2 scenes x 3 agents x 2 seeds without trajectories (so the report draws
    no trajectory figure and needs no `auvlab view`); the last cell is unfinished (no cell.json)."""
    cells = []
    for scene, dim in scenes.items():
        for agent, (agent_name, params, learner) in AGENTS.items():
            for seed in (1, 2):
                cell_dir = f"cells/{scene}/{agent}/seed-{seed}"
                cells.append({"id": f"{scene}/{agent}/seed-{seed}", "scene": scene, "agent": agent,
                              "agent_name": agent_name, "seed": seed, "learner": learner, "params": params,
                              "train_episodes": 6 if learner else 0, "dir": cell_dir})
                outcomes = OUTCOMES[seed - 1:] if agent != "greedy" else OUTCOMES[::-1]
                d = os.path.join(root, cell_dir)
                episodes_csv(os.path.join(d, "eval", "episodes.csv"), outcomes)
                summary_json(os.path.join(d, "eval", "summary.json"), outcomes, dim)
                if learner:
                    episodes_csv(os.path.join(d, "train", "episodes.csv"), OUTCOMES + OUTCOMES[:1])
                    summary_json(os.path.join(d, "train", "summary.json"), OUTCOMES + OUTCOMES[:1], dim)
                if len(cells) < len(scenes) * len(AGENTS) * 2:
                    write(os.path.join(d, "cell.json"), "{}\n")
    write(os.path.join(root, "experiment.json"),
          json.dumps({"name": name, "description": description, "git_revision": "test", "seeds": [1, 2],
                      "eval_episodes": len(OUTCOMES), "cells": cells}, indent=2))
    return len(cells)


def markdown_tables(md):
    """Every table of a Markdown text as a list of rows of cell texts, the header first; the separator
    row is checked and left out. A cell may hold an escaped pipe (\\|)."""
    tables, current = [], None
    for line in md.split("\n"):
        if not line.startswith("|"):
            current = None
            continue
        cells = [c.strip().replace("\\|", "|") for c in re.split(r"(?<!\\)\|", line.strip()[1:-1])]
        if current is None:
            current = [cells]
            tables.append(current)
        elif len(current) == 1 and all(re.fullmatch(r"-+", c) for c in cells):
            current.append(None)  # the separator, in its place
        else:
            current.append(cells)
    for t in tables:
        assert len(t) >= 2 and t[1] is None, f"a Markdown table without its separator row: {t[0]}"
        del t[1]
    return tables


class HtmlTables(html.parser.HTMLParser):
    """The tables of an HTML page: per table, its rows as (tag of each cell, text of each cell); also the
    page's <img> sources and every element's tag, in order."""

    def __init__(self):
        super().__init__()
        self.tables, self.images, self.tags = [], [], []
        self._cell = None

    def handle_starttag(self, tag, attrs):
        self.tags.append(tag)
        if tag == "table":
            self.tables.append([])
        elif tag == "tr":
            self.tables[-1].append([])
        elif tag in ("td", "th"):
            self._cell = [tag, ""]
        elif tag == "img":
            self.images.append(dict(attrs).get("src"))

    def handle_endtag(self, tag):
        if tag in ("td", "th") and self._cell:
            self.tables[-1][-1].append(tuple(self._cell))
            self._cell = None

    def handle_data(self, data):
        if self._cell:
            self._cell[1] += data


def html_page(text):
    parser = HtmlTables()
    parser.feed(text)
    parser.close()
    return parser


def assert_same_tables(md, page):
    """Every Markdown table is an HTML table, in order: a header row of <th> cells with the Markdown's
    header and one row of <td> cells per Markdown row, with the same texts."""
    expected, found = markdown_tables(md), html_page(page).tables
    assert len(found) == len(expected), f"{len(found)} HTML tables for {len(expected)} in the Markdown"
    for md_rows, rows in zip(expected, found):
        assert [tag for tag, _ in rows[0]] == ["th"] * len(md_rows[0]), f"header row {rows[0]}"
        assert [text for _, text in rows[0]] == md_rows[0]
        assert len(rows) == len(md_rows), f"{len(rows)} rows for the Markdown's {len(md_rows)}: {md_rows[0]}"
        for md_row, row in zip(md_rows[1:], rows[1:]):
            assert [tag for tag, _ in row] == ["td"] * len(md_row)
            assert [text for _, text in row] == md_row
    return expected
