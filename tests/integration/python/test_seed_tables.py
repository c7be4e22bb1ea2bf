"""The report's seed-level sections (tools/report/seed_tables.py, written by auvlab_report.py): the seeds
note of every table, the feature axis, and the whole report on an experiment directory written by the
test whose per-seed rates are chosen so that the IQMs, probabilities of improvement, margins, slope,
learning curve and Table 2 shares can be computed by hand. Run by ctest (Python.Pytest) with the other
Python tests."""
import json
import os
import subprocess
import sys

import numpy as np
import pytest

import report_pages

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "..", "..", "tools", "report"))
import seed_stats as st  # noqa: E402
import seed_tables  # noqa: E402

SCRIPT = os.path.join(HERE, "..", "..", "..", "tools", "report", "auvlab_report.py")


# --- the seeds note ---------------------------------------------------------------------------------

def run(scene, agent, seed, eval_seed, learner=True, episodes=4, stage=None):
    return {"scene": scene, "agent": agent, "seed": seed, "learner": learner, "train_seed": seed if learner else None,
            "eval_seed": eval_seed, "episodes": tuple(str(i) for i in range(episodes)), "stage": stage}


def test_the_note_names_training_and_evaluation_seeds_and_that_episodes_are_shared():
    runs = [run("f9", a, s, 100000 + s, learner=a != "greedy") for a in ("dhea", "greedy") for s in (1, 2, 3, 5)]
    assert seed_tables.seeds_note(runs) == (
        "Seeds: training seeds 1-3, 5; untrained agents at grid seeds 1-3, 5 (a grid seed sets their evaluation "
        "episodes where the file gives no eval_seed, and a planner's own seed); evaluation seeds 100001-100003, "
        "100005 (cell seed + 100000); all agents of a scene and seed ran "
        "the same evaluation episodes (one evaluation seed, episodes 0-3), as the paired tests need.")


def test_the_note_says_which_untrained_runs_repeat_another_row_for_row():
    # One evaluation seed for the grid: greedy (deterministic) gives the same rows at every grid seed, a
    # planner with a seed of its own does not.
    rows = (("episode", "0"), ("success", "1"))
    runs = ([{**run("f9", "greedy", s, 7, learner=False), "rows": rows} for s in (1, 2, 3)] +
            [{**run("f9", "rrt", s, 7, learner=False), "rows": (("episode", "0"), ("success", str(s % 2)))}
             for s in (1, 2)])
    assert "2 of their 5 runs repeat another run of the same agent and episodes row for row: a deterministic " \
           "agent, whose seed-level interval therefore has no width" in seed_tables.seeds_note(runs)


def test_the_note_lists_different_evaluation_seeds_and_says_the_episodes_do_not_pair():
    runs = [run("f9", "dhea", 1, 100001), run("f9", "dqn", 1, 100007), run("f9", "dhea", 2, 500),
            run("f9", "dqn", 2, 500)]
    note = seed_tables.seeds_note(runs)
    assert "evaluation seeds 500, 100001, 100007;" in note
    assert "NOT the same evaluation episodes across agents in f9 seed 1 (different evaluation seeds)" in note
    one = seed_tables.seeds_note([run("f9", "dhea", 1, 500), run("f9", "dhea", 2, 500)])
    assert "evaluation seed 500." in one and "paired" not in one  # one agent: nothing pairs


def test_the_note_warns_of_a_seed_in_the_tuning_range_and_of_unrecorded_seeds():
    assert "WARNING: seeds 990001 are in the tuning range [900000, 999999]" in seed_tables.seeds_note(
        [run("f9", "dhea", 1, 990001)])
    note = seed_tables.seeds_note([run("f9", "dhea", 1, None), run("f9", "dqn", 1, None)])
    assert "evaluation seeds not recorded (no eval/config.yaml)" in note
    assert "whether the agents ran the same evaluation episodes is not recorded" in note


def test_span_writes_runs_of_integers():
    assert seed_tables.span([5, 1, 2, 3, 7, 8]) == "1-3, 5, 7-8"
    assert seed_tables.span([4]) == "4"


# --- a grid written by the test ---------------------------------------------------------------------

SEEDS = (1, 2, 3, 4)
WORLDS = {"f9": ("open", 9), "f18": ("open", 18), "f36": ("open", 36), "dense": ("dense", 36)}
# Successes per seed (of 4 evaluation episodes); every other episode a collision, but greedy's last an exit.
FINAL = {"dhea_mecd": {"f9": [1, 2, 2, 3], "f18": [2, 3, 3, 4], "f36": [3, 4, 4, 4], "dense": [0, 0, 0, 0]},
         "dqn": {"f9": [0, 1, 1, 2], "f18": [0, 1, 1, 1], "f36": [0, 0, 0, 1], "dense": [0, 0, 0, 0]},
         "greedy": {s: [2, 2, 2, 2] for s in WORLDS}}
STAGE_2 = {"dhea_mecd": [0, 1, 1, 1], "dqn": [0, 0, 0, 1]}  # after 2 of the 4 training episodes, every scene
LEARNERS = ("dhea_mecd", "dqn")


def config(world, dim, block, seed):
    """A config.yaml as auvlab writes it: the resolved scene (its world, observation preset and agent),
    then the run's block with its seed."""
    return (f"scene:\n  name: tracking\n  workspace:\n    min: [-150, -150, -80]\n  seabed:\n    mesh: /x/{world}.obj\n"
            f"  observation:\n    preset: {dim}\n  agent:\n    name: anything\n{block}:\n  command: {block}\n"
            f"  seed: {seed}\n  episodes: 4\n")


def eval_dir(d, successes, world, dim, eval_seed, exits=0):
    outcomes = ["success"] * successes + ["collision"] * (4 - successes - exits) + ["out_of_bounds"] * exits
    lines = [report_pages.EPISODE_HEADER]
    for i, o in enumerate(outcomes):
        flags = [int(o == k) for k in ("success", "collision", "out_of_bounds")]
        length = 250 + 100 * (i % 2) if o == "success" else 150  # successes at 250 and 350 m
        lines.append(f"{i},1.0,100,{flags[0]},{flags[1]},{flags[2]},{3 * flags[0]},{length:.3f},{o}")
    report_pages.write(os.path.join(d, "episodes.csv"), "\n".join(lines) + "\n")
    report_pages.write(os.path.join(d, "summary.json"), json.dumps({
        "observation_dim": dim, "episodes": 4, "wall_time_s": 1.0, "mean_return": 1.0, "seed": eval_seed,
        "mean_path_length_m": float(np.mean([float(line.split(",")[7]) for line in lines[1:]])),
        **{f"{k}_rate": outcomes.count(k) / 4 for k in ("success", "collision", "out_of_bounds")}}))
    report_pages.write(os.path.join(d, "config.yaml"), config(world, dim, "run", eval_seed))


def seed_grid(root, eval_seed=lambda scene, agent, seed: 100000 + seed):
    cells = []
    for scene, (world, dim) in WORLDS.items():
        for agent, per_scene in FINAL.items():
            learner = agent in LEARNERS
            for i, seed in enumerate(SEEDS):
                cell_dir = f"cells/{scene}/{agent}/seed-{seed}"
                cells.append({"id": f"{scene}/{agent}/seed-{seed}", "scene": scene, "agent": agent, "agent_name": agent,
                              "seed": seed, "learner": learner, "params": {}, "train_episodes": 4 if learner else 0,
                              "dir": cell_dir})
                d = os.path.join(root, cell_dir)
                es = eval_seed(scene, agent, seed)
                eval_dir(os.path.join(d, "eval"), per_scene[scene][i], world, dim, es, exits=int(agent == "greedy"))
                if learner:
                    eval_dir(os.path.join(d, "eval-2"), STAGE_2[agent][i], world, dim, es)
                    report_pages.episodes_csv(os.path.join(d, "train", "episodes.csv"), ["collision"] * 4)
                    report_pages.write(os.path.join(d, "train", "config.yaml"), config(world, dim, "train", seed))
                report_pages.write(os.path.join(d, "cell.json"), "{}\n")
    report_pages.write(os.path.join(root, "experiment.json"), json.dumps(
        {"name": "seeds", "description": "", "git_revision": "test", "seeds": list(SEEDS), "eval_episodes": 4,
         "cells": cells}))


def report(root):
    subprocess.run([sys.executable, SCRIPT, str(root)], capture_output=True, text=True, check=True)
    pages = [open(os.path.join(root, "report", name)).read() for name in ("report.md", "report.html")]
    report_pages.assert_same_tables(*pages)
    return pages[0]


def table(md, first_header):
    """The Markdown table whose first header cell is FIRST_HEADER, as {first two cells: row}."""
    found = [t for t in report_pages.markdown_tables(md) if t[0][0] == first_header]
    assert found, first_header
    return found


def by_key(rows, width=2):
    return {tuple(r[:width]): r for r in rows[1:]}


def section(md, heading):
    start = md.index(f"## {heading}")
    end = md.find("\n## ", start + 1)
    return md[start:end if end >= 0 else len(md)]


@pytest.fixture(scope="module")
def seed_dir(tmp_path_factory):
    root = tmp_path_factory.mktemp("seeds")
    seed_grid(root)
    return root


@pytest.fixture(scope="module")
def seed_report(seed_dir):
    return report(seed_dir)


def test_the_per_seed_table_gives_each_seeds_rates_and_the_seeds_it_used(seed_dir, seed_report):
    rows = by_key(table(seed_report, "scene")[1], width=3)  # the second: rates first
    for (scene, agent, seed), row in rows.items():  # the rates are the cells' own summaries
        with open(os.path.join(seed_dir, "cells", scene, agent, f"seed-{seed}", "eval", "summary.json")) as f:
            summary = json.load(f)
        assert row[6:9] == [f"{100 * summary[k + '_rate']:.1f}" for k in ("success", "collision", "out_of_bounds")]
        assert float(row[9]) == pytest.approx(summary["mean_path_length_m"], rel=1e-3)
    assert rows["f9", "dhea_mecd", "3"] == ["f9", "dhea_mecd", "3", "3", "100003", "4", "50.0", "50.0", "0.0",
                                           "225", "300"]  # (250 + 350 + 150 + 150) / 4; (250 + 350) / 2
    assert rows["f36", "greedy", "4"][3:9] == ["-", "100004", "4", "50.0", "25.0", "25.0"]
    assert len(rows) == 4 * 3 * 4
    assert "evaluation seeds 100001-100004 (cell seed + 100000)" in section(seed_report, "Per seed")
    assert "one evaluation seed, episodes 0-3" in section(seed_report, "Per seed")


def test_the_iqm_table_trims_one_of_four_seeds_from_each_end(seed_report):
    rows = by_key(next(t for t in table(seed_report, "scene") if "success IQM % [95%]" in t[0]))
    iqm = {k: r[3].split(" [")[0] for k, r in rows.items()}
    # dhea_mecd on f9: 25, 50, 50, 75% -> 50; f18: 50, 75, 75, 100 -> 75; f36: 75, 100, 100, 100 -> 100.
    assert (iqm["f9", "dhea_mecd"], iqm["f18", "dhea_mecd"], iqm["f36", "dhea_mecd"]) == ("50.0", "75.0", "100.0")
    assert (iqm["f9", "dqn"], iqm["f18", "dqn"], iqm["f36", "dqn"]) == ("25.0", "25.0", "0.0")
    assert rows["f9", "greedy"][3:] == ["50.0 [50.0, 50.0]", "25.0 [25.0, 25.0]", "25.0 [25.0, 25.0]"]
    # Pooled over the four scenes (16 runs, 4 off each end): dhea_mecd's 0 x 4, 25, 50 x 3, 75 x 4, 100 x 4;
    # kept 25, 50 x 3, 75 x 4: 475 / 8 = 59.375.
    pooled = rows["all of f9, f18, f36, dense", "dhea_mecd"]
    assert pooled[2] == "16" and pooled[3].startswith("59.4 [")
    x = [np.array(v) / 4 for v in FINAL["dhea_mecd"].values()]
    assert pooled[3] == seed_tables.pct(st.iqm_interval(x))
    assert "10,000 resamples" in seed_report and "with fewer than 4 seeds it trims nothing" in seed_report


def test_the_probability_of_improvement_matrix(seed_report):
    success = table(seed_report, "f9 success: P(row better than column)")[0]
    assert success[0][1:] == ["dhea_mecd", "dqn"]
    # dhea_mecd 0.25, 0.5, 0.5, 0.75 against dqn 0, 0.25, 0.25, 0.5: 2 + 3.5 + 3.5 + 4 of 16 pairs.
    assert success[1][1] == "-" and success[1][2].startswith("0.81 [")
    assert success[2][1].startswith("0.19 [")
    collision = table(seed_report, "f36 collision: P(row better than column)")[0]
    # Collisions: dhea_mecd 0.25, 0, 0, 0 against dqn 1, 1, 1, 0.75: fewer in every pair.
    assert collision[1][2] == "1.00 [1.00, 1.00]" and collision[2][1] == "0.00 [0.00, 0.00]"
    assert "better = lower (fewer collisions)" in seed_report
    assert "dense success: P(row better than column)" in seed_report


def test_the_margin_against_the_feature_count_and_its_slope(seed_report):
    text = section(seed_report, "Does dhea_mecd's margin grow with the number of features?")
    rows = by_key(table(seed_report, "agent")[0], width=1)  # the first table headed "agent"
    header = table(seed_report, "agent")[0][0]
    assert header[1:4] == ["margin at f9 (9) [95%]", "margin at f18 (18) [95%]", "margin at f36 (36) [95%]"]
    dqn = rows["dqn",]
    assert [m.split(" [")[0] for m in dqn[1:4]] == ["+25.0", "+50.0", "+100.0"]
    # Margins 0.25, 0.5, 1.0 at 9, 18, 36 features: slope 10.5 / 378 = 1/36 per feature = 2.778 points.
    assert dqn[4].startswith("+2.778 [")
    ref = [np.array(FINAL["dhea_mecd"][s]) / 4 for s in ("f9", "f18", "f36")]
    other = [np.array(FINAL["dqn"][s]) / 4 for s in ("f9", "f18", "f36")]
    slope = st.margin_slope([9, 18, 36], ref, other)[-1]
    assert dqn[4] == seed_tables.slope_text(slope) and dqn[5] == seed_tables.slope_verdict(slope)
    assert dqn[5] == ("grows" if slope.low > 0 else "undecided at this budget")
    greedy = rows["greedy",]  # greedy's 50% everywhere: the margins are dhea_mecd's IQM - 50
    assert [m.split(" [")[0] for m in greedy[1:4]] == ["+0.0", "+25.0", "+50.0"]
    assert "Left off (another world): dense." in text
    assert "feature count is the cells' observation_dim" in text


def test_the_learning_curves_give_the_iqm_at_every_budget(seed_report):
    rows = by_key(next(t for t in table(seed_report, "scene") if "training episodes" in t[0]), width=3)
    # After 2 episodes: dhea_mecd 0, 25, 25, 25% -> 25; dqn 0, 0, 0, 25% -> 0. After 4 (eval/): the final IQMs.
    assert rows["f9", "dhea_mecd", "2"][3:5] == ["4", seed_tables.pct(st.iqm_interval([np.array([0, 1, 1, 1]) / 4]))]
    assert rows["f9", "dhea_mecd", "2"][4].startswith("25.0 [")
    assert rows["f36", "dqn", "2"][4].startswith("0.0 [") and rows["f36", "dhea_mecd", "4"][4].startswith("100.0 [")
    assert ("f9", "greedy", "4") not in rows  # only learners have curves
    assert "learning_curves.png" in seed_report


def test_what_the_intervals_support_is_only_what_they_exclude(seed_report):
    text = section(seed_report, "What the intervals support")
    for scene in ("f9", "f18", "f36"):
        x = np.array(FINAL["dhea_mecd"][scene]) / 4
        y = np.array(FINAL["dqn"][scene]) / 4
        e = st.iqm_difference([x], [y])
        stated = f"dhea_mecd's IQM success exceeds dqn's ({seed_tables.pct(e, signed=True)} points)"
        assert (stated in text) == (e.low > 0), scene
        if e.low <= 0:
            assert "dhea_mecd vs dqn" in text.split(f"{scene}, success:")[1].split("\n")[0]
    # On the dense field both always fail: equal on every resample, which states no difference.
    dense = text.split("dense, success: ")[1].split("\n")[0]
    assert dense.startswith("greedy's IQM success exceeds dhea_mecd's (+50.0 [50.0, 50.0] points)")
    assert "Undecided at this budget: dhea_mecd vs dqn." in dense
    assert "dense: is dhea_mecd better than every other agent on success (IQM over seeds)? no: better than 0, " \
           "worse than 1, undecided against 1 of the 2." in text
    assert "f36: is dhea_mecd better than every other agent on success (IQM over seeds)? yes" in text


def test_the_episode_tests_are_labelled_conditional_on_the_networks_and_table_2_covers_every_scene(seed_report):
    assert "## dhea_mecd against each agent, on the same evaluation episodes (conditional on the trained networks)" \
        in seed_report
    assert "nothing about another training seed" in seed_report
    paper = table(seed_report, "agent")[1]  # Table 2 in the paper's layout
    assert paper[0][1:6] == ["f9 (9): 200-300 m", "f9 (9): 300-350 m", "f9 (9): 350-400 m", "f9 (9): 400-500 m",
                             "f9 (9): other"]
    assert [h.split(":")[0] for h in paper[0][1::5]] == ["f9 (9)", "f18 (18)", "f36 (36)", "dense (36)"]
    rows = by_key(paper, width=1)
    # dhea_mecd's successes on f9: seeds with 1, 2, 2, 3 at 250, 350, 250, ... m: 5 at 250 m, 3 at 350 m.
    assert rows["dhea_mecd",][1:6] == [f"{100 * 5 / 8:.1f}", "0.0", f"{100 * 3 / 8:.1f}", "0.0", "0.0"]
    assert rows["dqn",][16:21] == ["-"] * 5  # no success on the dense field


def test_a_cell_evaluated_on_other_episodes_is_named_and_not_paired(tmp_path):
    seed_grid(tmp_path, eval_seed=lambda scene, agent, seed: 777 if (scene, agent, seed) == ("f9", "dqn", 2)
              else 100000 + seed)
    md = report(tmp_path)
    assert "NOT the same evaluation episodes across agents in f9 seed 2 (different evaluation seeds)" in md
    rows = next(t for t in report_pages.markdown_tables(md) if "success: dhea_mecd more / less often" in t[0])
    episodes = {(r[0], r[1]): r[2] for r in rows[1:]}
    assert episodes["f9", "dqn"] == "12" and episodes["f18", "dqn"] == "16"  # seed 2's 4 episodes left out on f9


# --- where the report script is installed ----------------------------------------------------------

ROOT = os.path.join(HERE, "..", "..", "..")
MODULES = sorted(f for f in os.listdir(os.path.join(ROOT, "tools", "report")) if f.endswith(".py"))


def test_the_build_and_install_trees_get_every_module_of_the_report():
    """`auvlab report` runs the copy in BUILD/share/auvlab/report (core/CMakeLists.txt) or the installed
    one (CMakeLists.txt): both lists must name every module of tools/report."""
    for cmake in ("CMakeLists.txt", os.path.join("core", "CMakeLists.txt")):
        text = open(os.path.join(ROOT, cmake)).read()
        missing = [m for m in MODULES if m not in text]
        assert not missing, f"{cmake}: add {', '.join(missing)} to the report's files"


def test_a_report_script_without_the_seed_modules_beside_it_writes_the_rest_and_says_so(tmp_path):
    tree = tmp_path / "share"
    tree.mkdir()
    for name in ("auvlab_report.py", "experiment_files.py", "paired.py"):
        with open(os.path.join(ROOT, "tools", "report", name)) as f:
            (tree / name).write_text(f.read())
    report_pages.synthetic_experiment(tmp_path / "exp")
    done = subprocess.run([sys.executable, str(tree / "auvlab_report.py"), str(tmp_path / "exp")],
                          capture_output=True, text=True, check=True)
    assert "report: the seed-level statistics are left out: No module named 'seed_tables'" in done.stderr
    md = open(tmp_path / "exp" / "report" / "report.md").read()
    assert "Not computed: No module named 'seed_tables' beside the report script" in md
    assert "## Cells" in md and "## Rates by scene and agent" in md
