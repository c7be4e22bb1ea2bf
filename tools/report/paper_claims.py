"""The report's verdict on the paper's claims (tools/report/auvlab_report.py): each claim of the DHEA-MECD
paper's results section turned into comparisons of seed-level IQMs (seed_stats.py, seed_tables.py), and
one verdict per claim from their stratified bootstrap intervals and nothing else:

  supported                 every comparison the claim needs lies on the claim's side (its 95% interval
                            excludes 0)
  not supported             at least one lies on the other side at the Bonferroni level over the
                            claim's m comparisons (its 1 - 0.05 / m interval excludes 0), so that m
                            chances of a wrong side do not add up
  undecided at this budget  neither: some interval holds 0
  not testable              the grid lacks cells the claim needs (an agent not run on a scene of the axis)

The first three are issue 38's words for a verdict; the fourth only a partial grid gives.

A claim over the feature axis (9 to 36 features on one world) holds on every scene of the axis; one
against "the compared methods" is against each of the paper's seven baselines (PPO, PDQN, SAC, DDPG,
TRPO, AC, DQN); the planners, MP-DQN and the supervised agents are beside the paper's claims. Without
plotting (tested in tests/integration/python/test_paper_claims.py)."""
import numpy as np

import seed_stats as st
import seed_tables as tables

PAPER_BASELINES = ("ppo", "pdqn", "sac", "ddpg", "trpo", "ac", "dqn")
PAPER_AXIS = (9, 18, 27, 36)
PAPER_FORM = "dhea_mecd_paper"  # the paper's configuration as written, judged on the same claims
DEGRADING = ("ppo", "sac", "ddpg")  # "exhibit a clear degradation in success rate as the dimension increases"
ABLATION_FEATURES = (18, 36)  # Fig. 8's panels
VERDICT = {1: "supported", -1: "not supported", 0: "undecided at this budget", None: "not testable"}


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


def signed(estimate, direction, m):
    """The sign of a statistic for the claim: ESTIMATE(level) gives its Estimate at an interval level,
    DIRECTION is +1 where a positive value is the claim's side. +1 where the 95% interval lies on the
    claim's side, -1 where the Bonferroni interval (1 - 0.05 / M) lies on the other, else 0."""
    s = tables.decided(estimate(st.LEVEL)) * direction
    if s < 0 and m > 1:
        s = -1 if tables.decided(estimate(1 - (1 - st.LEVEL) / m)) * direction < 0 else 0
    return s


def finite(values):
    """The scores that exist (a run's mean path without a successful episode is NaN)."""
    return values[~np.isnan(values)]


def comparison(runs, scene, ref, other, key, higher, m, budget=None):
    """(sign, why): the sign of IQM(REF) - IQM(OTHER) of KEY on SCENE for the claim that REF is better
    (signed); (None, "not run") if either has no run there, (None, "no successful run") if OTHER ran but
    none of its runs has a value (path lengths exist only for successes): then OTHER is left out."""
    x, raw = tables.scores(runs, scene, ref, key, budget), tables.scores(runs, scene, other, key, budget)
    if not len(x) or not len(raw):
        return None, "not run"
    x, y = finite(x), finite(raw)
    if not len(y) or not len(x):
        return None, "no successful run"
    return signed(lambda level: st.iqm_difference([x], [y], level=level), 1 if higher else -1, m), None


def against(runs, scene, ref, others, key, higher, m, budget=None):
    """(verdict, text) of REF against every one of OTHERS on SCENE: "better than 6 of 7; undecided
    against dqn". An agent not run leaves the scene not testable; one without successful runs (for a
    path score) is left out and named."""
    if not len(tables.scores(runs, scene, ref, key, budget)):
        return None, f"{ref} not run"
    found = {o: comparison(runs, scene, ref, o, key, higher, m, budget) for o in others}
    missing = [o for o, (_, why) in found.items() if why == "not run"]
    left = [o for o, (_, why) in found.items() if why == "no successful run"]
    signs = {o: s for o, (s, why) in found.items() if why is None}
    if not signs and not missing:
        return None, "-"
    worse = [o for o, s in signs.items() if s < 0]
    open_ = [o for o, s in signs.items() if s == 0]
    parts = [f"better than {len(signs) - len(worse) - len(open_)} of {len(signs)}"] if signs else []
    parts += [f"{label} {', '.join(names)}" for label, names in (
        ("worse than", worse), ("undecided against", open_), ("not run:", missing),
        ("no successful run:", left)) if names]
    return combined(list(signs.values()) + [None] * len(missing)), "; ".join(parts)


def axis_row(claim, test, ref, axis, per_scene):
    """A claim's table row over the axis: the scenes' texts and the claim's verdict from theirs (a scene
    without the runs it needs leaves the claim not testable, unless another is against it)."""
    signs = [per_scene[s][0] if s in per_scene else "" for s in axis]
    held = f"holds on {sum(v == 1 for v in signs)} of {len(per_scene)} scenes"
    return ([claim, test, ref] + [per_scene[s][1] if s in per_scene else "" for s in axis] +
            [held, VERDICT[combined(v for v in signs if v != "")]])


def one_row(claim, test, ref, axis, result):
    """A claim about the whole axis (a slope): its text in the axis column."""
    verdict, text = result
    return [claim, test, ref] + [""] * len(axis) + [text, VERDICT[verdict]]


def slope_sign(exp, runs, axis, agent, key, direction, m):
    """(sign, Estimate) of AGENT's IQM of KEY against the feature count over the AXIS scenes (DIRECTION
    +1: the claim is that it rises); (None, None) unless AGENT ran every scene of the axis."""
    scenes = [s for s in axis if len(tables.scores(runs, s, agent, key))]
    if len(scenes) < len(axis):
        return None, None
    dims, tasks = [exp.dim(s) for s in scenes], [tables.scores(runs, s, agent, key) for s in scenes]
    e = st.iqm_slope(dims, tasks)
    return signed(lambda level: st.iqm_slope(dims, tasks, level=level), direction, m), e


def margin_sign(exp, runs, axis, ref, other, m):
    """(sign, Estimate) of the slope of IQM success(REF) - IQM success(OTHER) against the feature count,
    for the claim that it grows; (None, None) unless both ran every scene of the axis."""
    if not all(len(tables.scores(runs, s, a, "success")) for s in axis for a in (ref, other)):
        return None, None
    dims = [exp.dim(s) for s in axis]
    ref_runs, other_runs = ([tables.scores(runs, s, a, "success") for s in axis] for a in (ref, other))
    e = st.margin_slope(dims, ref_runs, other_runs)[-1]
    return signed(lambda level: st.margin_slope(dims, ref_runs, other_runs, level=level)[-1], 1, m), e


def slopes_row(claim, test, ref, axis, found):
    """One row over several agents' slopes ({agent: (sign, Estimate)}): "rises for 2 of 3; sac: ..."."""
    have = {a: v for a, v in found.items() if v[1] is not None}
    text = f"on the claim's side for {sum(s == 1 for s, _ in have.values())} of {len(found)}" + "".join(
        f"; {a}: slope {tables.slope_text(e)}" for a, (s, e) in have.items() if s != 1) + "".join(
        f"; {a}: not every scene run" for a in found if a not in have)
    return one_row(claim, test, ref, axis, (combined(s for s, _ in found.values()), text))


def scene_claims(runs, stages, ref, axis, baselines):
    """The claims judged scene by scene against each baseline."""
    m = len(axis) * len(baselines)
    early = min((r["budget"] for r in stages if r["agent"] == ref and r["stage"] is not None), default=None)
    rows = []
    for claim, key, higher, test in (
            ("highest success rate at every feature count (Fig. 6)", "success", True, "IQM success"),
            ("lowest collision rate at every feature count (Fig. 7)", "collision", False, "IQM collision"),
            ("the largest share of successful trajectories in 200-300 m (Table 2)", "short_success", True,
             "IQM share of successes in 200-300 m"),
            ("shorter successful trajectories (Table 2; a proxy)", "path_success", False,
             "IQM mean path of successes")):
        per_scene = {s: against(runs, s, ref, baselines, key, higher, m) for s in axis}
        rows.append(axis_row(claim, test + " vs each baseline", ref, axis, per_scene))
    if early is not None:
        per_scene = {s: against(stages, s, ref, baselines, "success", True, m, early) for s in axis}
        rows.append(axis_row("faster convergence (Fig. 4: \"in most scenarios\"; here at every feature count)",
                             f"IQM success after {early} training episodes vs each baseline", ref, axis, per_scene))
    return rows


def axis_claims(exp, runs, ref, axis, baselines):
    """The claims about how a rate changes with the feature count."""
    margins = {b: margin_sign(exp, runs, axis, ref, b, len(baselines)) for b in baselines}
    return [slopes_row("the success margin grows with the feature count (Fig. 6)",
                       "slope of the IQM success margin per feature, vs each baseline", ref, axis, margins),
            one_row("its collision rate falls from 9 to 36 features (Fig. 7)", "slope of IQM collision per feature",
                    ref, axis, text_of(slope_sign(exp, runs, axis, ref, "collision", -1, 1)))]


def text_of(result):
    sign, e = result
    return sign, "-" if e is None else f"slope {tables.slope_text(e)} points per feature"


def ablation_rows(exp, stats, ref, axis):
    """Fig. 8 at 18 and 36 features (the whole axis if it has neither): without the encoder and attention
    early convergence is slower and the final success lower; without the multi-expert decision the final
    success is lower."""
    scenes = [s for s in axis if exp.dim(s) in ABLATION_FEATURES] or axis
    early = min((r["budget"] for r in stats["stage_runs"] if r["agent"] == ref and r["stage"] is not None),
                default=None)
    rows = []
    for ablation, what, budget in (("dhea_flat", "without the encoder and attention, slower early convergence", early),
                                   ("dhea_flat", "without the encoder and attention, lower success", None),
                                   ("dhea_single", "without the multi-expert decision, lower success", None)):
        pool = stats["stage_runs"] if budget is not None else stats["runs"]
        if not any(r["agent"] == ablation for r in pool):
            continue
        per_scene = {s: against(pool, s, ref, [ablation], "success", True, len(scenes), budget) for s in scenes}
        when = f"after {budget} training episodes" if budget is not None else "at the final budget"
        rows.append(axis_row(f"{what} (Fig. 8)", f"IQM success of {ref} vs {ablation} {when}", ref, axis,
                             per_scene))
    return rows


def baseline_rows(exp, runs, axis, baselines):
    """The paper's reading of its baselines: PPO's, SAC's and DDPG's success falls and the compared
    methods' collision rate rises as the features increase."""
    falls = {b: slope_sign(exp, runs, axis, b, "success", -1, len(DEGRADING)) for b in DEGRADING if b in baselines}
    rises = {b: slope_sign(exp, runs, axis, b, "collision", 1, len(baselines)) for b in baselines}
    rows = []
    if falls:
        rows.append(slopes_row("PPO's, SAC's and DDPG's success falls as the features increase (Fig. 6)",
                               "slope of IQM success per feature", ", ".join(falls), axis, falls))
    if rises:
        rows.append(slopes_row("the compared methods' collision rate rises with the features (Fig. 7)",
                               "slope of IQM collision per feature", "the baselines", axis, rises))
    return rows


def paragraph(exp, runs, axis, refs, baselines, missing):
    have = f"the paper's baselines in the grid: {', '.join(baselines) or 'none'}" + (
        f" (not in it: {', '.join(missing)})" if missing else "")
    dims = [exp.dim(s) for s in axis]
    lacking = [d for d in PAPER_AXIS if d not in dims]
    return ("Each claim of the paper's results section as comparisons of IQMs over seeds, each with its "
            + tables.BOOTSTRAP + ". A comparison counts for the claim where its 95% interval excludes 0 on the "
            "claim's side, against it where its interval at the Bonferroni level over the claim's m comparisons "
            "(1 - 0.05 / m) excludes 0 on the other. Verdict: supported (every comparison for the claim, on every "
            "scene of the axis), not supported (one against it), undecided at this budget (neither), not "
            f"testable (cells missing). The axis: {', '.join(f'{s}: {exp.dim(s)} features' for s in axis)}"
            + (f" (the paper's {', '.join(map(str, lacking))} not in the grid)" if lacking else "")
            + f"; 'each baseline' is {have}. Judged for {' and '.join(refs)}; the ablations against {refs[0]} at "
            f"{' and '.join(map(str, ABLATION_FEATURES))} features as in Fig. 8. Convergence: the paper compares "
            "averaged training returns; here the greedy success after the earliest stage budget stands for it. "
            "Trajectory length: each run's share of its successful episodes in 200-300 m and their mean path; a "
            "run without success has neither. Read collision beside success: an agent that rarely reaches a "
            "target may also rarely collide. " + tables.seeds_note(runs))


def claims_blocks(exp, stats, reference=tables.REFERENCE):
    """"The paper's claims": a row per claim and judged agent, the scenes of the feature axis as columns."""
    runs = stats["runs"]
    axis, _ = tables.dimension_axis(exp)
    refs = [r for r in (tables.reference_label(exp, reference), tables.reference_label(exp, PAPER_FORM)) if r]
    if not axis or not refs or not runs:
        return []
    baselines = [b for b in PAPER_BASELINES if any(r["agent"] == b for r in runs)]
    missing = [b for b in PAPER_BASELINES if b not in baselines]
    rows = [row for ref in refs for row in scene_claims(runs, stats["stage_runs"], ref, axis, baselines)
            + axis_claims(exp, runs, ref, axis, baselines)]
    rows += ablation_rows(exp, stats, refs[0], axis) + baseline_rows(exp, runs, axis, baselines)
    return [("h2", "The paper's claims, one verdict each"),
            ("p", paragraph(exp, runs, axis, refs, baselines, missing)),
            ("table", ["claim (paper)", "test", "agent"] + [f"{s} ({exp.dim(s)})" for s in axis] +
             ["over the axis", "verdict"], rows)]
