"""The report's verdict on the paper's claims (tools/report/auvlab_report.py): each claim of the DHEA-MECD
paper's results section turned into comparisons of seed-level IQMs (seed_stats.py, seed_tables.py), and
one verdict per claim from their 95% stratified bootstrap intervals and nothing else:

  supported     every comparison the claim needs lies on the claim's side (its interval excludes 0)
  contradicted  at least one lies on the other side
  undecided     neither: some interval holds 0 at this budget
  not testable  the grid lacks the cells the claim needs

A claim over the feature axis (9 to 36 features on one world) holds on every scene of the axis; one
against "the compared methods" is against each of the paper's seven baselines the grid has (PPO, PDQN,
SAC, DDPG, TRPO, AC, DQN); the planners, MP-DQN and the supervised agents are beside the paper's claims.
Without plotting (tested in tests/integration/python/test_paper_claims.py)."""
import numpy as np

import seed_stats as st
import seed_tables as tables

PAPER_BASELINES = ("ppo", "pdqn", "sac", "ddpg", "trpo", "ac", "dqn")
PAPER_FORM = "dhea_mecd_paper"  # the paper's configuration as written, judged on the same claims
DEGRADING = ("ppo", "sac", "ddpg")  # "exhibit a clear degradation in success rate as the dimension increases"
ABLATIONS = (("dhea_flat", "without the multi-head encoder and attention"),
             ("dhea_single", "without the multi-expert collaborative decision"))
VERDICT = {1: "supported", -1: "contradicted", 0: "undecided", None: "not testable"}


def combined(signs):
    """A claim's verdict from its comparisons' signs (+1 on the claim's side, -1 against, 0 undecided, None
    not testable): -1 if any is -1; else None if any is None (or there are none); else +1 if all are +1;
    else 0."""
    signs = list(signs)
    if -1 in signs:
        return -1
    if not signs or None in signs:
        return None
    return 1 if all(s == 1 for s in signs) else 0


def finite(values):
    return values[~np.isnan(values)]


def comparison(runs, scene, ref, other, key, higher, budget=None):
    """+1 if REF's IQM of KEY is better than OTHER's on SCENE (the interval of the difference excludes 0
    on the better side), -1 if worse, 0 if undecided; None if either has no run (a run without a value,
    the path length of a run without success, counts as none)."""
    x = finite(tables.scores(runs, scene, ref, key, budget))
    y = finite(tables.scores(runs, scene, other, key, budget))
    if not len(x) or not len(y):
        return None
    return tables.decided(st.iqm_difference([x], [y])) * (1 if higher else -1)


def against(runs, scene, ref, others, key, higher, budget=None):
    """The scene's verdict against every one of OTHERS and its text: "yes: 7 of 7" or "no: worse than dqn"."""
    signs = {o: comparison(runs, scene, ref, o, key, higher, budget) for o in others}
    signs = {o: s for o, s in signs.items() if s is not None}
    if not signs:
        return None, "-"
    verdict = combined(signs.values())
    worse = [o for o, s in signs.items() if s < 0]
    open_ = [o for o, s in signs.items() if s == 0]
    better = len(signs) - len(worse) - len(open_)
    text = f"better than {better} of {len(signs)}"
    if worse:
        text += f"; worse than {', '.join(worse)}"
    if open_:
        text += f"; undecided against {', '.join(open_)}"
    return verdict, text


def agent_slope(exp, runs, axis, agent, key):
    """The least squares slope of AGENT's IQM of KEY against the feature count over the AXIS scenes, with
    its interval (seeds resampled within each scene); None unless AGENT ran every scene of the axis."""
    scenes = [s for s in axis if len(tables.scores(runs, s, agent, key))]
    if len(scenes) < len(axis):
        return None
    return st.iqm_slope([exp.dim(s) for s in scenes], [tables.scores(runs, s, agent, key) for s in scenes])


def slope_row(exp, runs, axis, agent, key, falling):
    """(verdict, text) of "AGENT's KEY rate falls (FALLING) or rises with the features"."""
    e = agent_slope(exp, runs, axis, agent, key)
    if e is None:
        return None, "-"
    return tables.decided(e) * (-1 if falling else 1), f"slope {tables.slope_text(e)} points per feature"


def axis_row(claim, test, ref, axis, per_scene):
    """A claim's table row over the axis: the scenes' texts and the claim's verdict from theirs (a scene
    without the runs it needs leaves the claim not testable, unless another contradicts it)."""
    signs = [per_scene[s][0] for s in axis]
    verdict = combined(signs)
    held = f"holds on {sum(v == 1 for v in signs)} of {len(axis)} scenes"
    return [claim, test, ref] + [per_scene[s][1] for s in axis] + [held, VERDICT[verdict]]


def one_row(claim, test, ref, axis, result):
    """A claim about the whole axis (a slope): its text in the axis column."""
    verdict, text = result
    return [claim, test, ref] + [""] * len(axis) + [text, VERDICT[verdict]]


def reference_rows(exp, stats, ref, axis, baselines):
    """The claims judged for the learner REF against BASELINES over AXIS."""
    runs, stages = stats["runs"], stats["stage_runs"]
    early = min((r["budget"] for r in stages if r["agent"] == ref and r["stage"] is not None), default=None)
    rows = []
    for claim, key, higher, fig in (("highest success rate at every feature count", "success", True, "Fig. 6"),
                                    ("lowest collision rate at every feature count", "collision", False, "Fig. 7"),
                                    ("shorter successful trajectories", "path_success", False, "Table 2")):
        per_scene = {s: against(runs, s, ref, baselines, key, higher) for s in axis}
        rows.append(axis_row(f"{claim} ({fig})", f"IQM {key.replace('_', ' of ')} over seeds vs each baseline",
                             ref, axis, per_scene))
    if early is not None:
        per_scene = {s: against(stages, s, ref, baselines, "success", True, early) for s in axis}
        rows.append(axis_row("faster convergence (Fig. 4)", f"IQM success after {early} training episodes vs "
                             "each baseline", ref, axis, per_scene))
    dims = tables.dimension_results(exp, runs, ref)
    whole = {b: r for b, r in dims.items() if b in baselines and len(r["scenes"]) == len(axis)}
    slopes = {b: tables.decided(r["slope"]) for b, r in whole.items()}
    grows = [b for b, s in slopes.items() if s > 0]
    text = f"grows against {len(grows)} of {len(slopes)}" + "".join(
        f"; {b}: {tables.slope_verdict(whole[b]['slope'])}" for b in slopes if b not in grows)
    rows.append(one_row("the success margin grows with the feature count (Fig. 6)", "slope of IQM success "
                        "margin per feature vs each baseline", ref, axis,
                        (combined(list(slopes.values()) + [None] * (len(baselines) - len(slopes))),
                         text if slopes else "-")))
    rows.append(one_row("its collision rate falls from 9 to 36 features (Fig. 7)", "slope of IQM collision per "
                        "feature", ref, axis, slope_row(exp, runs, axis, ref, "collision", falling=True)))
    return rows


def ablation_rows(exp, stats, ref, axis):
    """Each ablation against the full learner REF at the final budget and at the earliest stage."""
    rows = []
    for ablation, what in ABLATIONS:
        if not any(r["agent"] == ablation for r in stats["runs"]):
            continue
        per_scene = {s: against(stats["runs"], s, ref, [ablation], "success", True) for s in axis}
        rows.append(axis_row(f"{what}, success falls (Fig. 8)", f"IQM success of {ref} vs {ablation}", ref, axis,
                             per_scene))
    return rows


def degrading_rows(exp, runs, axis, baselines):
    return [one_row(f"{b}'s success falls as the features increase (Fig. 6)", "slope of IQM success per feature",
                    b, axis, slope_row(exp, runs, axis, b, "success", falling=True))
            for b in DEGRADING if b in baselines]


def claims_blocks(exp, stats, reference=tables.REFERENCE):
    """"The paper's claims": a row per claim and judged learner, the scenes of the feature axis as columns."""
    runs = stats["runs"]
    axis, _ = tables.dimension_axis(exp)
    refs = [r for r in (tables.reference_label(exp, reference), tables.reference_label(exp, PAPER_FORM)) if r]
    if not axis or not refs or not runs:
        return []
    baselines = [b for b in PAPER_BASELINES if any(r["agent"] == b for r in runs)]
    missing = [b for b in PAPER_BASELINES if b not in baselines]
    rows = [row for ref in refs for row in reference_rows(exp, stats, ref, axis, baselines)]
    rows += ablation_rows(exp, stats, refs[0], axis) + degrading_rows(exp, runs, axis, baselines)
    have = f"the paper's baselines in the grid: {', '.join(baselines) or 'none'}" + (
        f" (not in it: {', '.join(missing)})" if missing else "")
    return [("h2", "The paper's claims, one verdict each"),
            ("p", "Each claim of the paper's results section as comparisons of IQMs over seeds, each with its "
                  + tables.BOOTSTRAP + ". A comparison counts for or against the claim only where the interval of "
                  "the difference (or of the slope) excludes 0. Verdict: supported (every comparison on the "
                  "claim's side), contradicted (at least one on the other side), undecided (neither), not testable "
                  "(cells missing). A claim over the feature axis must hold on every scene of it "
                  f"({', '.join(f'{s}: {exp.dim(s)} features' for s in axis)}); \"each baseline\" is {have}. "
                  f"Judged for {' and '.join(refs)}; the ablations against {refs[0]}. Trajectory length: each "
                  "run's mean path of its successful episodes; a run without success has none. "
                  + tables.seeds_note(runs)),
            ("table", ["claim (paper)", "test", "agent"] + [f"{s} ({exp.dim(s)})" for s in axis] +
             ["over the axis", "verdict"], rows)]
