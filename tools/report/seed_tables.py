"""The report's seed-level sections (tools/report/auvlab_report.py): statistics over runs (a run is one
seed's evaluation of a cell), computed by seed_stats.py, and the note every table carries on the seeds
it rests on. Each *_blocks function returns report blocks: ("h2" | "p", text) and ("table", header,
rows), which auvlab_report.py writes to report.md and report.html alike. Without plotting (tested
without matplotlib in tests/integration/python/test_seed_tables.py)."""
import itertools
import math

import numpy as np

import seed_stats as st
from experiment_files import TUNING_SEEDS

REFERENCE = "dhea_mecd"  # the agent entry (label and name) whose margins the dimension table gives
# (episodes.csv column, name in the tables, higher is better)
RATES = (("success", "success", True), ("collision", "collision", False), ("out_of_bounds", "out of bounds", False))
BOOTSTRAP = (f"95% stratified bootstrap interval ({st.RESAMPLES:,} resamples of the seeds, each agent's seeds "
             f"resampled with replacement within each scene, percentile interval, generator seed {st.RNG_SEED})")


# --- the runs -------------------------------------------------------------------------------------

def rates_of(rows):
    """A run's scores from its evaluation episodes: the share with success, collision, out_of_bounds,
    the mean path length over all episodes ("path") and over the successful ones ("path_success"), and
    the share of the successful ones in Table 2's shortest bin, 200-300 m ("short_success")."""
    found = {key: sum(r.get(key) == "1" for r in rows) / len(rows) for key, _, _ in RATES}
    lengths = [float(r["path_length_m"]) for r in rows]
    successes = [v for v, r in zip(lengths, rows) if r["success"] == "1"]
    found["path"] = float(np.mean(lengths))
    found["path_success"] = float(np.mean(successes)) if successes else math.nan
    found["short_success"] = sum(200 <= v < 300 for v in successes) / len(successes) if successes else math.nan
    return found


def final_budget(cell):
    """The training episodes behind a cell's eval/: the grid's budget, else the episodes trained."""
    return int(cell.get("train_episodes") or len(cell["train"]))


def evaluation(cell, budget=None):
    """One run: the cell's final evaluation (eval/), or its evaluation after BUDGET training episodes
    (eval-<BUDGET>/), with the seeds it used and its scores."""
    stage = cell["stages"][budget] if budget is not None else cell
    rows = stage["eval"]
    return {"scene": cell["scene"], "agent": cell["agent"], "seed": cell["seed"], "learner": bool(cell["learner"]),
            "train_seed": cell.get("train_seed"), "eval_seed": stage.get("eval_seed"),
            "episodes": tuple(r["episode"] for r in rows), "n": len(rows), "stage": budget,
            "rows": tuple(tuple(sorted(r.items())) for r in rows),
            "budget": final_budget(cell) if budget is None else budget, **rates_of(rows)}


def final_runs(exp):
    """The runs of every finished cell with evaluation episodes, in the grid's order."""
    return [evaluation(c) for c in exp.cells if c["done"] and c["eval"]]


def stage_runs(exp):
    """Every learner cell's runs at every budget: its eval-<N>/ stages and, if finished, its eval/ (which
    wins over a stage of the same budget)."""
    runs = []
    for c in exp.cells:
        if not c["learner"]:
            continue
        final = [evaluation(c)] if c["done"] and c["eval"] else []
        budgets = {r["budget"] for r in final}
        runs += [evaluation(c, b) for b in sorted(c["stages"]) if b not in budgets and c["stages"][b]["eval"]] + final
    return runs


def scores(runs, scene, agent, key, budget=None):
    """The runs' KEY scores of (scene, agent) (at BUDGET if given), by seed."""
    found = sorted((r["seed"], r[key]) for r in runs if r["scene"] == scene and r["agent"] == agent
                   and (budget is None or r["budget"] == budget))
    return np.array([v for _, v in found], float)


def ordered(exp, runs, learners_only=False):
    """The agents that have runs, in the grid's order (only learners if asked)."""
    have = {r["agent"] for r in runs if r["learner"] or not learners_only}
    return [a for a in exp.agents if a in have]


def reference_label(exp, reference=REFERENCE):
    """REFERENCE if the grid has an agent entry of that label and name evaluated without the supervisor."""
    return reference if any(c["agent"] == reference and c.get("agent_name", c["agent"]) == reference
                            and not c.get("supervisor") for c in exp.cells) else None


# --- which seeds a table rests on ------------------------------------------------------------------

def span(values):
    """Integers as runs: [1, 2, 3, 5] -> "1-3, 5"."""
    values, parts = sorted(set(values)), []
    for _, group in itertools.groupby(enumerate(values), lambda iv: iv[1] - iv[0]):
        g = [v for _, v in group]
        parts.append(str(g[0]) if len(g) == 1 else f"{g[0]}-{g[-1]}")
    return ", ".join(parts)


def evaluation_seeds_part(runs):
    seeds = sorted({r["eval_seed"] for r in runs if r["eval_seed"] is not None})
    unknown = sum(r["eval_seed"] is None for r in runs)
    if not seeds:
        return "evaluation seeds not recorded (no eval/config.yaml)"
    offsets = {r["eval_seed"] - r["seed"] for r in runs if r["eval_seed"] is not None}
    text = f"evaluation seed {seeds[0]}" if len(seeds) == 1 else f"evaluation seeds {span(seeds)}"
    if len(seeds) > 1 and len(offsets) == 1:
        text += f" (cell seed + {offsets.pop()})"
    return text + (f", not recorded for {unknown} runs" if unknown else "")


def shared_part(runs):
    """Whether the agents of each scene and seed ran the same evaluation episodes (the pairing of the
    episode-level tests); None when no scene and seed has two agents."""
    groups = {}
    for r in runs:
        groups.setdefault((r["scene"], r["seed"], r["stage"]), []).append(r)
    groups = {k: g for k, g in groups.items() if len({r["agent"] for r in g}) > 1}
    if not groups:
        return None
    if any(r["eval_seed"] is None for g in groups.values() for r in g):
        return "whether the agents ran the same evaluation episodes is not recorded"
    apart = [f"{scene} seed {seed}" + (f" after {stage} episodes" if stage is not None else "")
             for (scene, seed, stage), g in groups.items() if len({r["eval_seed"] for r in g}) > 1]
    if apart:
        more = f" and {len(apart) - 3} more" if len(apart) > 3 else ""
        return (f"NOT the same evaluation episodes across agents in {', '.join(apart[:3])}{more} "
                f"(different evaluation seeds): episodes there do not pair")
    episodes = {r["episodes"] for g in groups.values() for r in g}
    first = next(iter(episodes))
    same = f"episodes {first[0]}-{first[-1]}" if len(episodes) == 1 and first else "the episode indices each ran"
    return (f"all agents of a scene and seed ran the same evaluation episodes (one evaluation seed, {same}), "
            f"as the paired tests need")


def untrained_part(runs):
    """What a grid seed is to the untrained agents: their runs of one scene and evaluation seed that are
    the same row for row (a deterministic agent on shared episodes) are counted."""
    groups = {}
    for r in runs:
        if not r["learner"]:
            groups.setdefault((r["scene"], r["agent"], r["eval_seed"], r["stage"]), []).append(r.get("rows", ("run at seed", r["seed"])))
    repeated = sum(len(g) - len(set(g)) for g in groups.values())
    if not repeated:
        return "a grid seed sets their evaluation episodes where the file gives no eval_seed, and a planner's own seed"
    return (f"{repeated} of their {sum(len(g) for g in groups.values())} runs repeat another run of the same agent "
            f"and episodes row for row: a deterministic agent, whose seed-level interval therefore has no width; "
            f"the episode-level rates count such episodes once")


def seeds_note(runs):
    """What a table's numbers rest on: the training seeds, the evaluation seeds (listed when they
    differ), whether evaluation episodes are shared across agents, and any seed of the tuning range."""
    if not runs:
        return "Seeds: no finished evaluation."
    trained = sorted({r["train_seed"] for r in runs if r["learner"] and r["train_seed"] is not None})
    untrained = sorted({r["seed"] for r in runs if not r["learner"]})
    parts = [f"training seeds {span(trained)}"] if trained else []
    if untrained:
        parts.append(f"untrained agents at grid seeds {span(untrained)} ({untrained_part(runs)})")
    parts.append(evaluation_seeds_part(runs))
    shared = shared_part(runs)
    if shared:
        parts.append(shared)
    tuning = sorted(s for s in set(trained) | {r["eval_seed"] for r in runs if r["eval_seed"] is not None}
                    if TUNING_SEEDS[0] <= s <= TUNING_SEEDS[1])
    if tuning:
        parts.append(f"WARNING: seeds {span(tuning)} are in the tuning range [{TUNING_SEEDS[0]}, {TUNING_SEEDS[1]}]")
    return "Seeds: " + "; ".join(parts) + "."


# --- formatting ------------------------------------------------------------------------------------

def pct(e, signed=False):
    """An Estimate of a rate (or a difference of rates) in percent: "61.3 [54.0, 66.0]"."""
    value = f"{100 * e.value:+.1f}" if signed else f"{100 * e.value:.1f}"
    if math.isnan(e.low):
        return f"{value} [no interval: 1 seed]"
    return f"{value} [{100 * e.low:.1f}, {100 * e.high:.1f}]"


def prob(e):
    if math.isnan(e.low):
        return f"{e.value:.2f} [no interval: 1 seed]"
    return f"{e.value:.2f} [{e.low:.2f}, {e.high:.2f}]"


def decided(e):
    """+1 if the interval lies above 0, -1 if below, 0 if it holds 0 (or there is none)."""
    return 0 if math.isnan(e.low) else 1 if e.low > 0 else -1 if e.high < 0 else 0


# --- the tables ------------------------------------------------------------------------------------

def per_seed_blocks(runs):
    rows = [[r["scene"], r["agent"], r["seed"], r["train_seed"] if r["learner"] else "-",
             "-" if r["eval_seed"] is None else r["eval_seed"], r["n"]] +
            [f"{100 * r[key]:.1f}" for key, _, _ in RATES] + [r["path"], r["path_success"]] for r in runs]
    return [("h2", "Per seed: each run's evaluation"),
            ("p", "One row per finished cell: its evaluation episodes' rates in percent and mean path lengths "
                  "(over all episodes, and over the successful ones). " + seeds_note(runs)),
            ("table", ["scene", "agent", "seed", "training seed", "evaluation seed", "episodes", "success %",
                       "collision %", "out of bounds %", "mean path (m)", "mean path of successes (m)"], rows)]


def iqm_row(runs, scenes, agent):
    return [st.iqm_interval([scores(runs, s, agent, key) for s in scenes]) for key, _, _ in RATES]


def iqm_blocks(exp, runs):
    rows, agents = [], ordered(exp, runs)
    if max(len(scores(runs, s, a, "success")) for s in exp.scenes for a in agents) < 2:
        return [("h2", "Interquartile mean over seeds"),
                ("p", "Every agent has one seed per scene: no statistic over seeds (the per-seed table holds the "
                      "runs).")]
    for scene in exp.scenes:
        for agent in agents:
            if len(scores(runs, scene, agent, "success")):
                rows.append([scene, agent, len(scores(runs, scene, agent, "success"))] +
                            [pct(e) for e in iqm_row(runs, [scene], agent)])
    if len(exp.scenes) > 1:
        for agent in agents:
            have = [s for s in exp.scenes if len(scores(runs, s, agent, "success"))]
            if len(have) > 1:
                seeds = sum(len(scores(runs, s, agent, "success")) for s in have)
                rows.append([f"all of {', '.join(have)}", agent, seeds] + [pct(e) for e in iqm_row(runs, have, agent)])
    return [("h2", "Interquartile mean over seeds"),
            ("p", "Per scene and agent, the IQM of the seeds' rates in percent with its " + BOOTSTRAP + ". The "
                  "IQM is rliable's: the mean of the pooled run scores without the lowest and highest "
                  "floor(n/4) of the n (scipy.stats.trim_mean(x, 0.25)); with fewer than 4 seeds it trims nothing "
                  "and is the mean. The rows \"all of ...\" pool an agent's runs over those scenes, resampled "
                  "within each scene (the strata). With one seed there is no seed-to-seed variation to resample; "
                  "with few, a percentile interval never reaches beyond the lowest and the highest seed's score, so "
                  "it shows the spread these seeds had rather than where another seed would land. "
                  + seeds_note(runs)),
            ("table", ["scene", "agent", "seeds", "success IQM % [95%]", "collision IQM % [95%]",
                       "out of bounds IQM % [95%]"], rows)]


def improvement_matrix(runs, scene, learners, key, higher):
    """Rows X, columns Y: P(X better than Y) on SCENE with its interval ("-" on the diagonal); each pair
    is bootstrapped once, P(Y > X) being 1 - P(X > Y) on every resample."""
    cell = {}
    for i, j in itertools.combinations(range(len(learners)), 2):
        e = st.improvement_interval([scores(runs, scene, learners[i], key)], [scores(runs, scene, learners[j], key)],
                                    higher_is_better=higher)
        cell[i, j], cell[j, i] = e, st.Estimate(1 - e.value, 1 - e.high, 1 - e.low)
    return [[learners[i]] + ["-" if i == j else prob(cell[i, j]) for j in range(len(learners))]
            for i in range(len(learners))]


def improvement_blocks(exp, runs):
    blocks = []
    for scene in exp.scenes:
        here = [r for r in runs if r["scene"] == scene and r["learner"]]
        learners = ordered(exp, here, learners_only=True)
        if len(learners) < 2:
            continue
        for key, name, higher in RATES[:2]:
            better = "higher" if higher else "lower (fewer collisions)"
            blocks += [("p", f"{scene}, {name} rate, better = {better}. " + seeds_note(here)),
                       ("table", [f"{scene} {name}: P(row better than column)"] + learners,
                        improvement_matrix(runs, scene, learners, key, higher))]
    if not blocks:
        return []
    return [("h2", "Probability of improvement between learners, over seeds"),
            ("p", "P(X > Y): the chance that a seed of X (row) scores better than a seed of Y (column) on the same "
                  "scene, the Mann-Whitney U statistic over the seed pairs divided by their number, a tie counting "
                  "1/2 (rliable's probability_of_improvement), with its " + BOOTSTRAP + "; X's and Y's seeds are "
                  "resampled independently. P(Y > X) = 1 - P(X > Y). 0.5: no tendency either way.")] + blocks


# --- the agent x dimension comparison ---------------------------------------------------------------

def dimension_axis(exp):
    """(the scenes of the feature axis by feature count, the scenes left off): of the scenes on one world
    (Experiment.world: the resolved scene without its observation preset, agent and supervisor), the
    first group in the grid's order with the most distinct feature counts; none if no group has two."""
    groups = {}
    for s in exp.scenes:
        if exp.dim(s) is not None:
            groups.setdefault(exp.world(s), []).append(s)
    best = max(groups.values(), key=lambda g: len({exp.dim(s) for s in g}), default=[])
    if len({exp.dim(s) for s in best}) < 2:
        return [], list(exp.scenes)
    return sorted(best, key=exp.dim), [s for s in exp.scenes if s not in best]


def dimension_results(exp, runs, reference=REFERENCE):
    """Per other agent: the margins IQM success(reference) - IQM success(agent) on the axis scenes both
    ran and the slope of the margin against the feature count, with intervals:
    {agent: {"scenes": [...], "margins": [Estimate], "slope": Estimate}}; {} without the reference."""
    reference = reference_label(exp, reference)
    axis, _ = dimension_axis(exp)
    found = {}
    for agent in ordered(exp, runs):
        if reference is None or agent == reference:
            continue
        scenes = [s for s in axis if all(len(scores(runs, s, a, "success")) for a in (reference, agent))]
        if len({exp.dim(s) for s in scenes}) < 2:
            continue
        est = st.margin_slope([exp.dim(s) for s in scenes], [scores(runs, s, reference, "success") for s in scenes],
                              [scores(runs, s, agent, "success") for s in scenes])
        found[agent] = {"scenes": scenes, "margins": est[:-1], "slope": est[-1]}
    return found


def slope_verdict(e):
    if math.isnan(e.low):
        return "no interval (1 seed)"
    return {1: "grows", -1: "shrinks", 0: "undecided at this budget"}[decided(e)]


def slope_text(e):
    if math.isnan(e.low):
        return f"{100 * e.value:+.3f} [no interval: 1 seed]"
    return f"{100 * e.value:+.3f} [{100 * e.low:+.3f}, {100 * e.high:+.3f}]"


def dimension_blocks(exp, runs, results, reference=REFERENCE):
    if not results:
        return []
    axis, off = dimension_axis(exp)
    rows = []
    for agent, r in results.items():
        margins = dict(zip(r["scenes"], r["margins"]))
        rows.append([agent] + [pct(margins[s], signed=True) if s in margins else "-" for s in axis] +
                    [slope_text(r["slope"]), slope_verdict(r["slope"])])
    used = [x for x in runs if x["scene"] in axis and (x["agent"] == reference or x["agent"] in results)]
    left = f" Left off (another world): {', '.join(off)}." if off else ""
    return [("h2", f"Does {reference}'s margin grow with the number of features?"),
            ("p", f"Per agent: IQM success of {reference} minus the agent's, in percentage points, on each scene of "
                  f"the feature axis ({', '.join(f'{s}: {exp.dim(s)} features' for s in axis)}; the feature count "
                  f"is the cells' observation_dim), and the least squares slope of that margin against the "
                  f"feature count, in points per feature; each with its " + BOOTSTRAP + ", margins and slope from "
                  f"the same resamples. \"grows\" only where the slope's interval lies above 0, \"shrinks\" "
                  f"where below." + left + " " + seeds_note(used)),
            ("table", ["agent"] + [f"margin at {s} ({exp.dim(s)}) [95%]" for s in axis] +
             ["slope, points per feature [95%]", "margin with features"], rows)]


# --- learning curves --------------------------------------------------------------------------------

def learning_curves(exp, runs):
    """{scene: {learner: [(budget, seeds, success Estimate, collision Estimate), ...]}}: the IQM over seeds
    at every training budget the cells were evaluated at (RUNS: stage_runs); {} when no cell has an
    evaluation at an intermediate budget (eval-<N>/)."""
    if not any(c["stages"] for c in exp.cells):
        return {}
    curves = {}
    for scene in exp.scenes:
        for agent in ordered(exp, [r for r in runs if r["scene"] == scene], learners_only=True):
            budgets = sorted({r["budget"] for r in runs if r["scene"] == scene and r["agent"] == agent})
            curves.setdefault(scene, {})[agent] = [
                (b, len(scores(runs, scene, agent, "success", b)),
                 *[st.iqm_interval([scores(runs, scene, agent, key, b)]) for key in ("success", "collision")])
                for b in budgets]
    return curves


def learning_blocks(runs, curves):
    if not curves:
        return []
    rows = [[scene, agent, b, n, pct(s), pct(c)] for scene, agents in curves.items()
            for agent, points in agents.items() for b, n, s, c in points]
    return [("h2", "Learning curves: IQM over seeds at each training budget"),
            ("p", "Each learner cell evaluated greedily after the training episodes of its stages (eval-<N>/) and "
                  "at its final budget (eval/); per scene, learner and budget the IQM of the seeds' rates in "
                  "percent with its " + BOOTSTRAP + ". " + seeds_note(runs)),
            ("table", ["scene", "agent", "training episodes", "seeds", "success IQM % [95%]",
                       "collision IQM % [95%]"], rows)]


# --- what the intervals support ----------------------------------------------------------------------

def pairs_of(exp, runs, scene, reference):
    """The pairs the support section compares on SCENE: every two learners, and the reference against
    every agent that is not trained."""
    here = [r for r in runs if r["scene"] == scene]
    learners = ordered(exp, here, learners_only=True)
    others = [a for a in ordered(exp, here) if a not in learners]
    pairs = list(itertools.combinations(learners, 2))
    if reference in learners:
        pairs += [(reference, a) for a in others]
    return pairs


def negated(e):
    return st.Estimate(-e.value, -e.high, -e.low)


def difference_sentence(a, b, e, higher):
    """For E = IQM(A) - IQM(B) of a rate: "A's IQM success exceeds B's (+x [lo, hi] points)", or for a rate
    where lower is better "A's IQM collision rate is below B's (-x [lo, hi] points)", the better agent
    first; None when the interval holds 0."""
    d = decided(e)
    if d == 0:
        return None
    if (d > 0) != higher:
        a, b, e = b, a, negated(e)
    if higher:
        return f"{a}'s IQM success exceeds {b}'s ({pct(e, signed=True)} points)"
    return f"{a}'s IQM collision rate is below {b}'s ({pct(e, signed=True)} points)"


def scene_support(exp, runs, scene, reference):
    """The section's lines for one scene: per metric the supported differences and the undecided pairs,
    and whether the reference is above every other agent on success."""
    lines, pairs = [], pairs_of(exp, runs, scene, reference)
    if not pairs:
        return []
    for key, name, higher in RATES[:2]:
        supported, undecided, wins = [], [], {}
        for a, b in pairs:
            e = st.iqm_difference([scores(runs, scene, a, key)], [scores(runs, scene, b, key)])
            sentence = difference_sentence(a, b, e, higher)
            (supported if sentence else undecided).append(sentence or f"{a} vs {b}")
            if reference in (a, b):
                sign = decided(e) * (1 if a == reference else -1) * (1 if higher else -1)
                wins[b if a == reference else a] = sign
        lines.append(f"{scene}, {name}: " + ("; ".join(supported) if supported else "no difference supported") +
                     (f". Undecided at this budget: {', '.join(undecided)}." if undecided else "."))
        if wins:
            better, worse = sum(v > 0 for v in wins.values()), sum(v < 0 for v in wins.values())
            every = "yes" if better == len(wins) else "no" if worse else "undecided at this budget"
            lines.append(f"{scene}: is {reference} better than every other agent on {name} (IQM over seeds)? {every}: "
                         f"better than {better}, worse than {worse}, undecided against {len(wins) - better - worse} "
                         f"of the {len(wins)}.")
    return lines


def dimension_support(results, reference):
    lines = []
    for agent, r in results.items():
        v = slope_verdict(r["slope"])
        lines.append(f"{reference}'s IQM success margin over {agent} with the features ({', '.join(r['scenes'])}): "
                     f"{v} (slope {slope_text(r['slope'])} points per feature).")
    return lines


def support_blocks(exp, runs, results, reference=REFERENCE):
    """"What the intervals support": generated from the intervals above and nothing else."""
    ref = reference_label(exp, reference)
    lines = [line for scene in exp.scenes for line in scene_support(exp, runs, scene, ref)]
    lines += dimension_support(results, ref)
    if not lines:
        return []
    n = min(len(scores(runs, r["scene"], r["agent"], "success")) for r in runs)
    against = f", and {ref} against every agent that is not trained" if ref else ""
    return [("h2", "What the intervals support"),
            ("p", "A difference is stated only where the 95% stratified bootstrap interval of the difference of IQMs "
                  f"over seeds ({st.RESAMPLES:,} resamples, each agent's seeds resampled independently) excludes 0; "
                  f"every other pair is undecided at this budget. Pairs: every two learners{against}. Few seeds make "
                  f"these intervals narrow: with {n} seeds a resample of one agent takes one of at most "
                  f"{st.distinct_resamples(n)} distinct sets, and percentile intervals from so few runs cover less "
                  f"than their nominal 95%. " + seeds_note(runs))] + [("p", line) for line in lines]
