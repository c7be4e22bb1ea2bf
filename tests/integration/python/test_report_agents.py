"""The report's choice of DHEA-MECD's variants (tools/report/auvlab_report.py): the full learner and its
two ablations by their parameters, never a cell evaluated under the supervisor. Run by ctest
(Python.Pytest) with the other Python tests."""
import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "..", "tools", "report"))
import auvlab_report  # noqa: E402


class Grid:
    def __init__(self, cells):
        self.cells = cells


def cell(label, params=None, supervisor=None):
    c = {"agent": label, "agent_name": "dhea_mecd", "params": params or {}}
    if supervisor:
        c["supervisor"] = supervisor
    return c


def test_the_full_learner_is_never_its_supervised_variant_whatever_the_order():
    grid = Grid([cell("dhea_supervised", supervisor="rrtconnect"), cell("dhea_flat", {"encoder": "flat"}),
                 cell("dhea_mecd"), cell("dhea_single", {"decision": "single"}),
                 {"agent": "mpdqn", "agent_name": "mpdqn", "params": {}}])
    assert auvlab_report.ablation_agents(grid) == {
        "full": "dhea_mecd", "flat encoder": "dhea_flat", "single expert": "dhea_single"}


def test_a_grid_with_only_the_supervised_variant_has_no_full_learner():
    assert auvlab_report.ablation_agents(Grid([cell("dhea_supervised", supervisor="rrtconnect")])) == {}
