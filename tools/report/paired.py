"""Paired comparisons of agents on the same evaluation episodes. Every cell of a scene and seed is
evaluated on the same episodes (the same start, targets and world, episode for episode), so two agents
can be compared on the episodes where one of them does better: a two-sided sign test on those episodes
(McNemar's exact test where each seed has episodes of its own; where the seeds share one evaluation seed,
each episode counts once, with its seeds' mean). It detects differences that two overlapping
Wilson intervals of the pooled rates leave open. Without plotting (tested without matplotlib)."""
import math


def sign_test(wins, losses):
    """Two-sided exact binomial test of `wins` against `losses` at p = 1/2 (McNemar's exact test)."""
    n = wins + losses
    if n == 0:
        return 1.0
    tail = sum(math.comb(n, i) for i in range(min(wins, losses) + 1)) / 2 ** n
    return min(1.0, 2 * tail)


def holm(ps):
    """Holm's step-down adjustment of the p-values `ps` (one family: a scene's comparisons on one metric),
    in their order: each adjusted p controls the family-wise error rate, as Bonferroni but less strictly."""
    order = sorted(range(len(ps)), key=lambda i: ps[i])
    adjusted, running = [0.0] * len(ps), 0.0
    for rank, i in enumerate(order):
        running = max(running, min(1.0, (len(ps) - rank) * ps[i]))
        adjusted[i] = running
    return adjusted


def episode_identity(cell, row):
    """Which evaluation episode a row is: its evaluation seed (cells that do not record it: their cell
    seed, as every cell then evaluated on a seed of its own) and its index. Cells of one evaluation seed
    share their episodes, seed after seed."""
    seed = cell.get("eval_seed")
    return ("eval seed", seed) if seed is not None else ("cell seed", cell["seed"]), row["episode"]


def episode_shares(cells, key):
    """{episode identity: the share of CELLS (one per training seed) that ran it with KEY set}."""
    counts = {}
    for c in cells:
        if not c["done"]:
            continue
        for r in c["eval"]:
            hit, ran = counts.get(episode_identity(c, r), (0, 0))
            counts[episode_identity(c, r)] = (hit + (r[key] == "1"), ran + 1)
    return {e: hit / ran for e, (hit, ran) in counts.items()}


def episode_differences(reference_cells, other_cells, key):
    """For every evaluation episode both agents ran, the reference's share of seeds with KEY set minus the
    other's: one number per episode, the unit the test counts. Where every cell has episodes of its own
    (one per seed) a difference is -1, 0 or 1, and the sign test below is McNemar's exact test on the
    discordant pairs; where the seeds share their episodes (one evaluation seed for the grid), an episode
    counts once, with the seeds' mean, since one episode's outcomes across seeds are not independent."""
    ref, other = episode_shares(reference_cells, key), episode_shares(other_cells, key)
    return [ref[e] - other[e] for e in ref if e in other]


def paired_rows(exp, reference):
    """Per scene, `reference` against every other agent: [scene, agent, episodes, then for success and
    for collision "reference higher / agent higher" (episodes), the sign test's p and that p
    Holm-adjusted over the scene's comparisons on the metric]."""
    rows = []
    for scene in exp.scenes:
        ref_cells = exp.of(scene, reference)
        found = []
        for agent in exp.agents:
            if agent == reference:
                continue
            diffs = [episode_differences(ref_cells, exp.of(scene, agent), key) for key in ("success", "collision")]
            if diffs[0]:
                found.append((agent, len(diffs[0]), [(sum(d > 0 for d in ds), sum(d < 0 for d in ds)) for ds in diffs]))
        p = [[sign_test(*counts[k]) for _, _, counts in found] for k in (0, 1)]
        p_holm = [holm(p[0]), holm(p[1])]
        for i, (agent, n, counts) in enumerate(found):
            row = [scene, agent, n]
            for k in (0, 1):
                row += [f"{counts[k][0]} / {counts[k][1]}", f"{p[k][i]:.2g}", f"{p_holm[k][i]:.2g}"]
            rows.append(row)
    return rows
