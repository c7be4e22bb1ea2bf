"""The report's verdict on the paper's claims (tools/report/paper_claims.py) on the grid that
test_seed_tables.py writes, whose per-seed rates make each comparison's side known by hand: dhea_mecd
against the one paper baseline in it (dqn) on the feature axis f9 / f18 / f36, and the verdict rules
(a claim needs every scene of the axis; one comparison against it contradicts it). Run by ctest
(Python.Pytest) with the other Python tests."""
import os
import sys

import numpy as np

from test_seed_tables import FINAL, STAGE_2, by_key, section, seed_dir, seed_report, table  # noqa: F401

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "..", "tools", "report"))
import experiment_files  # noqa: E402
import paper_claims  # noqa: E402
import seed_stats as st  # noqa: E402
import seed_tables  # noqa: E402

AXIS = ("f9", "f18", "f36")


def claims(md):
    return by_key(table(md, "claim (paper)")[0], width=3)


def side(x, y, higher=True):
    """+1 / -1 / 0 as the claims read an IQM difference of X over Y."""
    return seed_tables.decided(st.iqm_difference([np.asarray(x, float)], [np.asarray(y, float)])) * (1 if higher else -1)


def test_a_verdict_is_contradicted_by_one_comparison_against_it_and_needs_every_comparison():
    assert paper_claims.combined([1, 1, 1]) == 1
    assert paper_claims.combined([1, 0, 1]) == 0
    assert paper_claims.combined([1, None]) is None  # a scene without its runs: not testable
    assert paper_claims.combined([1, None, -1, 0]) == -1  # against the claim wherever it is
    assert paper_claims.combined([]) is None


def test_success_and_collision_claims_follow_the_intervals_on_every_scene_of_the_axis(seed_report):
    rows = claims(seed_report)
    success = rows["highest success rate at every feature count (Fig. 6)", "IQM success over seeds vs each baseline",
                   "dhea_mecd"]
    signs = [side(np.array(FINAL["dhea_mecd"][s]) / 4, np.array(FINAL["dqn"][s]) / 4) for s in AXIS]
    assert success[3:6] == ["better than 1 of 1" if v == 1 else "better than 0 of 1; undecided against dqn"
                            for v in signs]
    assert signs[2] == 1  # f36: 75-100% against 0-25%
    assert success[6] == f"holds on {signs.count(1)} of 3 scenes"
    assert success[7] == ("supported" if signs == [1, 1, 1] else "undecided")
    collision = rows["lowest collision rate at every feature count (Fig. 7)",
                     "IQM collision over seeds vs each baseline", "dhea_mecd"]
    assert collision[5] == "better than 1 of 1"  # f36: collisions 25, 0, 0, 0% against 100, 100, 100, 75%


def test_a_run_without_success_has_no_path_length_and_one_run_decides_nothing(seed_report):
    path = claims(seed_report)["shorter successful trajectories (Table 2)", "IQM path of success over seeds vs each "
                               "baseline", "dhea_mecd"]
    # f36: dqn succeeded on one seed only (one episode, 250 m): a single run, no interval, undecided.
    assert path[5] == "better than 0 of 1; undecided against dqn"
    # f9: successes alternate 250 and 350 m, so a seed with 1, 2, 3 successes has a mean path of 250, 300,
    # 283.3 m; dhea_mecd (1, 2, 2, 3 successes) 250, 300, 300, 283.3 against dqn's (0, 1, 1, 2) 250, 250, 300.
    f9 = side([250, 300, 300, 850 / 3], [250, 250, 300], higher=False)
    assert path[3] == {1: "better than 1 of 1", -1: "better than 0 of 1; worse than dqn",
                       0: "better than 0 of 1; undecided against dqn"}[f9]
    assert path[7] == ("contradicted" if f9 == -1 or "worse" in path[4] else "undecided")


def test_the_slope_claims_read_the_margin_and_the_collision_rate_against_the_feature_count(seed_dir, seed_report):
    rows = claims(seed_report)
    falls = rows["its collision rate falls from 9 to 36 features (Fig. 7)", "slope of IQM collision per feature",
                 "dhea_mecd"]
    # Collision IQMs 50, 25, 0% at 9, 18, 36 features: -6.75 / 378 per feature, -1.786 points.
    e = st.iqm_slope([9, 18, 36], [1 - np.array(FINAL["dhea_mecd"][s]) / 4 for s in AXIS])
    assert falls[6] == f"slope {seed_tables.slope_text(e)} points per feature" and falls[6].startswith("slope -1.786 [")
    assert falls[7] == {1: "contradicted", -1: "supported", 0: "undecided"}[seed_tables.decided(e)]
    grows = rows["the success margin grows with the feature count (Fig. 6)",
                 "slope of IQM success margin per feature vs each baseline", "dhea_mecd"]
    margin = st.margin_slope([9, 18, 36], [np.array(FINAL["dhea_mecd"][s]) / 4 for s in AXIS],
                             [np.array(FINAL["dqn"][s]) / 4 for s in AXIS])[-1]
    assert grows[7] == {1: "supported", -1: "contradicted", 0: "undecided"}[seed_tables.decided(margin)]


def test_convergence_is_judged_at_the_earliest_evaluated_budget(seed_report):
    rows = claims(seed_report)
    early = rows["faster convergence (Fig. 4)", "IQM success after 2 training episodes vs each baseline", "dhea_mecd"]
    v = side(np.array(STAGE_2["dhea_mecd"]) / 4, np.array(STAGE_2["dqn"]) / 4)
    assert early[3:6] == ["better than 1 of 1" if v == 1 else "better than 0 of 1; undecided against dqn"] * 3


def test_the_paragraph_names_the_baselines_missing_and_agents_absent_get_no_rows(seed_report):
    text = section(seed_report, "The paper's claims, one verdict each")
    assert "the paper's baselines in the grid: dqn (not in it: ppo, pdqn, sac, ddpg, trpo, ac)" in text
    assert "f9: 9 features, f18: 18 features, f36: 36 features" in text  # the axis; dense is another world
    agents = {k[2] for k in claims(seed_report)}
    assert agents == {"dhea_mecd"}  # no paper configuration, no ablation, no ppo / sac / ddpg in this grid


def test_a_scene_of_the_axis_without_its_runs_leaves_a_claim_not_testable(seed_dir):
    exp = experiment_files.Experiment(str(seed_dir))
    runs = [r for r in seed_tables.final_runs(exp) if not (r["scene"] == "f18" and r["agent"] == "dqn")]
    blocks = paper_claims.claims_blocks(exp, {"runs": runs, "stage_runs": seed_tables.stage_runs(exp)})
    rows = by_key([blocks[-1][1]] + blocks[-1][2], width=3)
    success = rows["highest success rate at every feature count (Fig. 6)", "IQM success over seeds vs each baseline",
                   "dhea_mecd"]
    assert success[4] == "-" and success[7] == "not testable"
    grows = rows["the success margin grows with the feature count (Fig. 6)",
                 "slope of IQM success margin per feature vs each baseline", "dhea_mecd"]
    assert grows[7] == "not testable"  # the margin against dqn lacks f18
