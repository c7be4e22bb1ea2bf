"""The report's verdict on the paper's claims (tools/report/paper_claims.py) on the grid that
test_seed_tables.py writes, whose per-seed rates make each comparison's side known by hand: dhea_mecd
against the one paper baseline in it (dqn) on the feature axis f9 / f18 / f36, and the verdict rules (a
claim needs every scene of the axis and every baseline run there; one comparison against it, at the
Bonferroni level, makes it not supported). Run by ctest (Python.Pytest) with the other Python tests."""
import os
import sys

from test_seed_tables import by_key, section, seed_dir, seed_report, table  # noqa: F401

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "..", "tools", "report"))
import experiment_files  # noqa: E402
import paper_claims  # noqa: E402
import seed_tables  # noqa: E402

SUCCESS = "highest success rate at every feature count (Fig. 6)", "IQM success vs each baseline"


def claims(md):
    return by_key(table(md, "claim (paper)")[0], width=3)


def rows_of(seed_dir, relabel=None, drop=()):
    """The claims table of the test's grid with its runs relabelled ({agent: new name}, an agent may be
    copied under a second name with a list) and some (scene, agent) runs dropped."""
    exp = experiment_files.Experiment(str(seed_dir))
    stats = {"runs": seed_tables.final_runs(exp), "stage_runs": seed_tables.stage_runs(exp)}
    for key, runs in stats.items():
        out = []
        for r in runs:
            for name in (relabel or {}).get(r["agent"], [r["agent"]]):
                if (r["scene"], name) not in drop:
                    out.append(dict(r, agent=name))
        stats[key] = out
    exp.agents = list(exp.agents) + [n for names in (relabel or {}).values() for n in names if n not in exp.agents]
    blocks = paper_claims.claims_blocks(exp, stats)
    return by_key([blocks[-1][1]] + blocks[-1][2], width=3)


def test_a_verdict_is_not_supported_with_one_comparison_against_it_and_needs_every_comparison():
    assert paper_claims.combined([1, 1, 1]) == 1
    assert paper_claims.combined([1, 0, 1]) == 0
    assert paper_claims.combined([1, None]) is None  # a scene without its runs: not testable
    assert paper_claims.combined([1, None, -1, 0]) == -1  # against the claim wherever it is
    assert paper_claims.combined([]) is None


def test_success_and_collision_claims_hold_on_two_of_three_scenes_and_are_undecided(seed_report):
    rows = claims(seed_report)
    # dhea_mecd against dqn: f9 25-75% against 0-50% (the difference's interval [0, 50] holds 0); f18
    # 50-100% against 0-25%, f36 75-100% against 0-25% (every resample apart).
    assert rows[SUCCESS + ("dhea_mecd",)][3:] == ["better than 0 of 1; undecided against dqn", "better than 1 of 1",
                                                  "better than 1 of 1", "holds on 2 of 3 scenes", "undecided at this budget"]
    collision = rows["lowest collision rate at every feature count (Fig. 7)", "IQM collision vs each baseline",
                     "dhea_mecd"]
    assert collision[3:] == ["better than 0 of 1; undecided against dqn", "better than 1 of 1", "better than 1 of 1",
                             "holds on 2 of 3 scenes", "undecided at this budget"]


def test_table_2s_claims_are_not_supported_on_f18_where_dqns_one_success_each_is_at_250_m(seed_report):
    rows = claims(seed_report)
    # Successes alternate 250 and 350 m: on f18 dhea_mecd's seeds (2, 3, 3, 4 successes) have 1/2, 2/3,
    # 2/3, 1/2 of them in 200-300 m and mean paths 300, 283.3, 283.3, 300 m; dqn's (0, 1, 1, 1) all at
    # 250 m: share 1 and 250 m on every resample, so dhea_mecd is worse at any level.
    share = rows["the largest share of successful trajectories in 200-300 m (Table 2)",
                 "IQM share of successes in 200-300 m vs each baseline", "dhea_mecd"]
    path = rows["shorter successful trajectories (Table 2; a proxy)", "IQM mean path of successes vs each baseline",
                "dhea_mecd"]
    for row in (share, path):
        assert row[4] == "better than 0 of 1; worse than dqn" and row[7] == "not supported"


def test_the_slope_claims_read_the_margin_and_the_collision_rate_against_the_feature_count(seed_report):
    rows = claims(seed_report)
    falls = rows["its collision rate falls from 9 to 36 features (Fig. 7)", "slope of IQM collision per feature",
                 "dhea_mecd"]
    # Collision IQMs 50, 25, 0% at 9, 18, 36 features: centred x -12, -3, 15; -6.75 / 378 per feature.
    assert falls[6].startswith("slope -1.786 [") and falls[7] == "supported"
    grows = rows["the success margin grows with the feature count (Fig. 6)",
                 "slope of the IQM success margin per feature, vs each baseline", "dhea_mecd"]
    # Margins 25, 50, 100 points at 9, 18, 36: +2.778 points per feature, its interval above 0.
    assert grows[6:] == ["on the claim's side for 1 of 1", "supported"]


def test_convergence_is_judged_at_the_earliest_evaluated_budget(seed_report):
    rows = claims(seed_report)
    early = rows["faster convergence (Fig. 4: \"in most scenarios\"; here at every feature count)",
                 "IQM success after 2 training episodes vs each baseline", "dhea_mecd"]
    # After 2 episodes dhea_mecd's seeds 0, 25, 25, 25% against dqn's 0, 0, 0, 25%: IQM 25 against 0, but
    # resamples of four equal-looking seeds overlap ([0, 25] holds 0) on every scene.
    assert early[3:] == ["better than 0 of 1; undecided against dqn"] * 3 + ["holds on 0 of 3 scenes", "undecided at this budget"]


def test_the_paragraph_names_the_baselines_missing_the_axis_and_the_rules(seed_report):
    text = section(seed_report, "The paper's claims, one verdict each")
    assert "'each baseline' is the paper's baselines in the grid: dqn (not in it: ppo, pdqn, sac, ddpg, trpo, ac)" \
        in text
    assert "f9: 9 features, f18: 18 features, f36: 36 features (the paper's 27 not in the grid)" in text
    assert "Bonferroni level over the claim's m comparisons" in text
    assert {k[2] for k in claims(seed_report)} == {"dhea_mecd", "the baselines"}  # no paper form, no ablation


def test_a_baseline_not_run_on_a_scene_leaves_the_claim_not_testable(seed_dir):
    # dqn's runs also as ppo, then ppo's f18 runs dropped: f18 has one baseline of two.
    rows = rows_of(seed_dir, relabel={"dqn": ["dqn", "ppo"]}, drop={("f18", "ppo")})
    success = rows[SUCCESS + ("dhea_mecd",)]
    assert success[4] == "better than 1 of 1; not run: ppo" and success[7] == "not testable"
    path = rows["shorter successful trajectories (Table 2; a proxy)", "IQM mean path of successes vs each baseline",
                "dhea_mecd"]
    assert path[7] == "not supported"  # f18 against dqn stands, whatever ppo would have done
    degrade = rows["PPO's, SAC's and DDPG's success falls as the features increase (Fig. 6)",
                   "slope of IQM success per feature", "ppo"]
    assert degrade[6:] == ["on the claim's side for 0 of 1; ppo: not every scene run", "not testable"]


def test_the_ablations_are_judged_at_18_and_36_features_early_and_at_the_end(seed_dir):
    # dqn's runs as dhea_flat (and dhea_single): dhea_mecd ahead on f18 and f36 at the end, undecided
    # after 2 episodes; f9 is not an ablation scene.
    rows = rows_of(seed_dir, relabel={"dqn": ["dqn", "dhea_flat", "dhea_single"]})
    early = rows["without the encoder and attention, slower early convergence (Fig. 8)",
                 "IQM success of dhea_mecd vs dhea_flat after 2 training episodes", "dhea_mecd"]
    assert early[3:] == ["", "better than 0 of 1; undecided against dhea_flat",
                         "better than 0 of 1; undecided against dhea_flat", "holds on 0 of 2 scenes", "undecided at this budget"]
    for ablation, what in (("dhea_flat", "without the encoder and attention"),
                           ("dhea_single", "without the multi-expert decision")):
        final = rows[f"{what}, lower success (Fig. 8)", f"IQM success of dhea_mecd vs {ablation} at the final budget",
                     "dhea_mecd"]
        assert final[3:] == ["", "better than 1 of 1", "better than 1 of 1", "holds on 2 of 2 scenes", "supported"]
