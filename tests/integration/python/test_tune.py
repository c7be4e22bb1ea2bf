"""The pure parts of `auvlab tune`'s driver (tools/tune/auvlab_tune.py): the search space read from
`auvlab plugins --json`, the values given to auvlab, best.yaml, trials.csv, the objective and the budgets;
and, against the built binary, that every learner declares a search space of the same kind and that
docs/tuning.md's table is the one the declarations give. Run by ctest (Python.Pytest) with the other
Python tests; the study itself is tests/integration/test_tune.cpp."""
import csv
import datetime
import io
import json
import math
import os
import subprocess
import sys

import optuna
import pytest
from optuna.distributions import CategoricalDistribution, FloatDistribution, IntDistribution
from optuna.trial import TrialState, create_trial

ROOT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "..")
sys.path.insert(0, os.path.join(ROOT, "tools", "tune"))
import auvlab_tune as tune  # noqa: E402

PLUGINS = {"plugins": [
    {"alias": "greedy", "kind": "agent", "params": []},
    {"alias": "toy", "kind": "learner", "params": [
        {"name": "lr", "type": "real", "default": "0.001", "min": 1e-7, "max": 1.0, "choices": [],
         "search": {"low": 0.0001, "high": 0.003, "log": True}},
        {"name": "hidden", "type": "int", "default": "128", "min": 4, "max": 4096, "choices": []},
        {"name": "batch_size", "type": "int", "default": "64", "min": 1, "max": 4096, "choices": [],
         "search": {"low": 32, "high": 256, "log": True}},
        {"name": "group", "type": "string", "default": "bearing", "min": 0, "max": 0,
         "choices": ["bearing", "preset", "none"], "search": {"choices": ["bearing", "preset"]}},
        {"name": "masking", "type": "bool", "default": "true", "min": 0, "max": 1, "choices": [],
         "search": {"choices": ["false", "true"]}},
        {"name": "seed", "type": "int", "default": "1", "min": 0, "max": 2000000000, "choices": []},
    ]},
]}


def test_the_search_space_is_the_declared_one_in_declaration_order():
    space = tune.search_space(PLUGINS, "toy")
    assert [p.name for p in space] == ["lr", "batch_size", "group", "masking"]
    lr, batch, group, masking = space
    assert lr.default_value() == 0.001 and isinstance(lr.default_value(), float)
    assert batch.default_value() == 64 and isinstance(batch.default_value(), int)
    assert group.choices() == ["bearing", "preset"] and group.default_value() == "bearing"
    assert masking.choices() == [False, True] and masking.default_value() is True
    assert lr.describe() == "[0.0001, 0.003] log" and group.describe() == "{bearing, preset}"


def test_fixed_parameters_leave_the_search_and_search_chooses_a_subset():
    assert [p.name for p in tune.search_space(PLUGINS, "toy", fixed=("lr", "group"))] == ["batch_size", "masking"]
    assert [p.name for p in tune.search_space(PLUGINS, "toy", only=["masking", "lr"])] == ["lr", "masking"]


@pytest.mark.parametrize("alias,only,fixed,message", [
    ("nothing", None, (), "unknown learner 'nothing'; learners: toy"),
    ("greedy", None, (), "unknown learner 'greedy'"),
    ("toy", ["hidden"], (), "parameter 'hidden' of learner 'toy' is not searchable"),
    ("toy", ["width"], (), "declares no parameter 'width'"),
    ("toy", ["lr"], ("lr",), "'lr' is also fixed"),
    ("toy", None, ("lr", "batch_size", "group", "masking"), "has nothing to search"),
    ("toy", None, ("widht",), "declares no parameter 'widht'"),
])
def test_what_cannot_be_searched_is_bad_input(alias, only, fixed, message):
    with pytest.raises(tune.BadInput, match=message.replace("(", r"\(").replace(")", r"\)")):
        tune.search_space(PLUGINS, alias, only, fixed)


def test_an_enqueued_default_is_suggested_as_it_is_and_samples_stay_in_the_space():
    space = tune.search_space(PLUGINS, "toy")
    study = optuna.create_study(direction="maximize", sampler=optuna.samplers.RandomSampler(seed=3))
    study.enqueue_trial({p.name: p.default_value() for p in space})
    first = study.ask()
    assert {p.name: p.suggest(first) for p in space} == {"lr": 0.001, "batch_size": 64, "group": "bearing",
                                                          "masking": True}
    for _ in range(20):
        t = study.ask()
        v = {p.name: p.suggest(t) for p in space}
        assert 0.0001 <= v["lr"] <= 0.003 and 32 <= v["batch_size"] <= 256
        assert v["group"] in ("bearing", "preset") and v["masking"] in (False, True)


def test_values_are_given_to_auvlab_in_its_spelling():
    lr, batch, group, masking = tune.search_space(PLUGINS, "toy")
    assert tune.cli_value(lr, 0.00031622776601683794) == "0.00031622776601683794"
    assert float(tune.cli_value(lr, 1e-05)) == 1e-05
    assert tune.cli_value(batch, 64) == "64"
    assert tune.cli_value(group, "preset") == "preset"
    assert tune.cli_value(masking, False) == "false" and tune.cli_value(masking, True) == "true"


def test_best_yaml_is_an_agent_entry_after_its_comments():
    text = tune.best_entry_yaml("dqn", "dqn", {"lr": 0.0003, "gamma": 0.97, "batch_size": 64, "decay": 1e-05,
                                              "space_group": "preset", "param_masking": False},
                                comments=["auvlab tune study runs/t: dqn", "(second line)"])
    assert text == ("# auvlab tune study runs/t: dqn\n# (second line)\n"
                    "- {label: dqn, name: dqn, params: {lr: 0.0003, gamma: 0.97, batch_size: 64, decay: 1.0e-05, "
                    "space_group: preset, param_masking: false}}\n")


def test_yaml_scalars_keep_type_and_quote_what_yaml_would_misread():
    assert tune.yaml_scalar(True) == "true" and tune.yaml_scalar(3) == "3"
    assert tune.yaml_scalar(2.5e-06) == "2.5e-06" and tune.yaml_scalar(1e-05) == "1.0e-05"
    assert tune.yaml_scalar(0.1) == "0.1"
    assert tune.yaml_scalar("bearing") == "bearing"
    assert tune.yaml_scalar("yes") == '"yes"' and tune.yaml_scalar("a b") == '"a b"'
    assert tune.yaml_scalar("-x") == '"-x"'


def frozen(number, state, value=None, intermediate=None, params=None, attrs=None):
    dists = {"lr": FloatDistribution(1e-4, 3e-3, log=True), "batch_size": IntDistribution(32, 256, log=True),
             "group": CategoricalDistribution(["bearing", "preset"]),
             "masking": CategoricalDistribution([False, True])}
    params = params or {}
    t = create_trial(state=state, value=value, params=params, distributions={k: dists[k] for k in params},
                     intermediate_values=intermediate or {}, user_attrs=attrs or {})
    t.number = number
    t.datetime_start = datetime.datetime(2026, 12, 24, 10, 0, 0)
    t.datetime_complete = datetime.datetime(2026, 12, 24, 10, 1, 30)
    return t


def test_trials_csv_has_a_row_per_trial_with_its_budgets_parameters_and_note():
    space = tune.search_space(PLUGINS, "toy")
    p0 = {"lr": 0.001, "batch_size": 64, "group": "bearing", "masking": True}
    p1 = {"lr": 0.0002, "batch_size": 128, "group": "preset", "masking": False}
    trials = [
        frozen(1, TrialState.PRUNED, 0.1, {50: 0.1}, p1, {"last_eval": {"episodes": 50, "success_rate": 0.1,
                                                                         "mean_return": -3.5}}),
        frozen(0, TrialState.COMPLETE, 0.6, {50: 0.2, 100: 0.6}, p0,
               {"defaults": True, "last_eval": {"episodes": 100, "success_rate": 0.6, "mean_return": 40.0}}),
        frozen(2, TrialState.FAIL, None, {}, p1, {"interrupted": True}),
        frozen(3, TrialState.COMPLETE, 0.6, {50: 0.3, 100: 0.6}, p1, {"retry_of": 2}),
    ]
    rows = list(csv.DictReader(io.StringIO(tune.trials_csv(trials, space, [50, 100]))))
    assert list(rows[0]) == ["number", "state", "value", "value_at_50", "value_at_100", "lr", "batch_size",
                             "group", "masking", "success_rate", "mean_return", "episodes", "duration_s", "note"]
    assert [r["number"] for r in rows] == ["0", "1", "2", "3"]
    assert [r["state"] for r in rows] == ["COMPLETE", "PRUNED", "FAIL", "COMPLETE"]
    assert rows[0]["value"] == "0.6" and rows[0]["value_at_50"] == "0.2" and rows[0]["value_at_100"] == "0.6"
    assert rows[1]["value_at_100"] == "" and rows[2]["value"] == ""
    assert (rows[0]["lr"], rows[0]["batch_size"], rows[0]["group"], rows[0]["masking"]) == \
        ("0.001", "64", "bearing", "true")
    assert rows[1]["masking"] == "false" and rows[1]["mean_return"] == "-3.5" and rows[1]["episodes"] == "50"
    assert rows[0]["duration_s"] == "90.0"
    assert rows[0]["note"] == "the declared defaults"
    assert rows[2]["note"] == "interrupted" and rows[3]["note"] == "rerun of trial 2"
    # The best is the highest complete value, the earlier of equal ones; interrupted trials do not count.
    assert tune.best_trial(trials).number == 0
    assert [tune.counted(t) for t in sorted(trials, key=lambda t: t.number)] == [True, True, False, True]
    assert tune.best_trial([trials[0], trials[2]]) is None  # pruned and failed only


def test_the_objective_is_the_success_rate_with_the_return_breaking_ties():
    assert tune.objective({"success_rate": 0.5, "mean_return": 0.0}) == 0.5
    a = tune.objective({"success_rate": 0.5, "mean_return": 120.0})
    b = tune.objective({"success_rate": 0.5, "mean_return": 80.0})
    c = tune.objective({"success_rate": 0.5 - 1 / 10000, "mean_return": 1e9})
    assert a > b > 0.5 > c
    assert math.isclose(tune.objective({"success_rate": 0.0, "mean_return": -1e12}), -1e-4, rel_tol=1e-9)


def test_the_budgets_are_increasing_and_end_at_the_episodes():
    assert tune.eval_points("", 200) == [50, 100, 150, 200]
    assert tune.eval_points("", 2) == [1, 2]
    assert tune.eval_points("100,50", 200) == [50, 100, 200]
    assert tune.eval_points("2,4", 4) == [2, 4]
    for bad, message in (("0", "not a positive"), ("a", "not a positive"), ("300", "beyond --episodes 200")):
        with pytest.raises(tune.BadInput, match=message):
            tune.eval_points(bad, 200)


def test_the_markdown_table_lists_each_learners_searched_parameters():
    table = tune.search_space_markdown(PLUGINS)
    assert table.splitlines()[2] == ("| `toy` | `lr` [0.0001, 0.003] log (0.001); `batch_size` [32, 256] log (64); "
                                     "`group` {bearing, preset} (bearing); `masking` {false, true} (true) |")
    assert "greedy" not in table


def test_a_journal_cut_off_by_a_kill_is_made_readable(tmp_path):
    journal = tmp_path / "journal.log"
    journal.write_bytes(b'{"op_code": 0}\n{"op_co')
    os.symlink(str(journal), str(journal) + ".lock")
    tune.repair_journal(str(journal))
    assert journal.read_bytes() == b'{"op_code": 0}\n'
    assert not os.path.lexists(str(journal) + ".lock")


def test_a_journal_whose_first_entry_was_cut_off_is_made_empty(tmp_path):
    journal = tmp_path / "journal.log"
    journal.write_bytes(b'{"op_code": 0, "wor')
    tune.repair_journal(str(journal))
    assert journal.read_bytes() == b""


def test_a_file_that_is_no_journal_or_a_link_is_refused_and_left_whole(tmp_path):
    notes = tmp_path / "journal.log"
    notes.write_bytes(b"my lab journal\nday 2: important notes")
    with pytest.raises(tune.BadInput, match="is not an Optuna journal"):
        tune.repair_journal(str(notes))
    assert notes.read_bytes() == b"my lab journal\nday 2: important notes"
    elsewhere = tmp_path / "elsewhere.log"
    elsewhere.write_bytes(b'{"op_code": 0}\n{"op_co')
    link = tmp_path / "study" / "journal.log"
    link.parent.mkdir()
    os.symlink(str(elsewhere), str(link))
    with pytest.raises(tune.BadInput, match="is a symbolic link"):
        tune.repair_journal(str(link))
    assert elsewhere.read_bytes() == b'{"op_code": 0}\n{"op_co'


# Against the built binary: the shipped declarations.

def shipped_plugins():
    binary = os.environ.get("AUVLAB_BINARY")
    if not binary or not os.path.exists(binary):
        pytest.skip("AUVLAB_BINARY (the built auvlab) is not set")
    return json.loads(subprocess.run([binary, "plugins", "--json"], check=True, capture_output=True,
                                     text=True).stdout)


def test_every_learner_declares_three_to_six_searched_parameters_around_its_defaults():
    learners = [p for p in shipped_plugins()["plugins"] if p["kind"] == "learner"]
    assert {"dqn", "mpdqn", "pdqn", "ddpg", "sac", "ppo", "trpo", "ac", "dhea_mecd"} <= {p["alias"] for p in learners}
    for p in learners:
        searched = [d for d in p["params"] if "search" in d]
        assert 3 <= len(searched) <= 6, p["alias"]
        names = {d["name"] for d in searched}
        assert names & {"lr", "lr_experts"}, p["alias"]  # every learner's step size is searched
        for d in searched:
            sp = d["search"]
            if "choices" in sp:
                assert d["default"] in sp["choices"], (p["alias"], d["name"])
            else:
                assert d["min"] <= sp["low"] < sp["high"] <= d["max"], (p["alias"], d["name"])
                assert sp["low"] <= float(d["default"]) <= sp["high"], (p["alias"], d["name"])
                assert not sp["log"] or sp["low"] > 0
            assert d["name"] not in ("seed", "threads"), (p["alias"], d["name"])


def test_docs_tuning_md_holds_the_table_the_declarations_give():
    table = tune.search_space_markdown(shipped_plugins())
    with open(os.path.join(ROOT, "docs", "tuning.md")) as f:
        page = f.read()
    begin, end = "<!-- search-space-table: begin -->\n", "<!-- search-space-table: end -->"
    assert begin in page and end in page
    assert page.split(begin)[1].split(end)[0] == table, \
        "docs/tuning.md's table is stale: regenerate it with tools/tune/search_space_table.py"
