"""Paired comparisons of agents on the same evaluation episodes. Every cell of a scene and seed is
evaluated on the same episodes (the same start, targets and world, episode for episode), so two agents
can be compared on the episodes where exactly one of them succeeds (or collides): McNemar's exact test,
i.e. a two-sided sign test on those discordant episodes. It detects differences that two overlapping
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


def episode_pairs(reference_cells, other_cells):
    """(reference row, other row) for every evaluation episode both agents ran: same seed, same episode,
    and the same evaluation seed (the cells' eval/config.yaml; cells that do not record it pair by seed)."""
    by_seed = {c["seed"]: (c.get("eval_seed"), {r["episode"]: r for r in c["eval"]})
               for c in reference_cells if c["done"]}
    pairs = []
    for c in other_cells:
        eval_seed, ref = by_seed.get(c["seed"], (None, None))
        if not c["done"] or ref is None or eval_seed != c.get("eval_seed"):
            continue
        pairs += [(ref[r["episode"]], r) for r in c["eval"] if r["episode"] in ref]
    return pairs


def discordant(pairs, key):
    """Episodes where only the reference has `key` set, and where only the other agent has."""
    only_ref = sum(a[key] == "1" and b[key] != "1" for a, b in pairs)
    only_other = sum(b[key] == "1" and a[key] != "1" for a, b in pairs)
    return only_ref, only_other


def paired_rows(exp, reference):
    """Per scene, `reference` against every other agent: [scene, agent, episodes, then for success and
    for collision "reference only / agent only", the sign test's p and that p Holm-adjusted over the
    scene's comparisons on the metric]."""
    rows = []
    for scene in exp.scenes:
        ref_cells = exp.of(scene, reference)
        found = []
        for agent in exp.agents:
            pairs = episode_pairs(ref_cells, exp.of(scene, agent)) if agent != reference else []
            if pairs:
                found.append((agent, len(pairs), [discordant(pairs, key) for key in ("success", "collision")]))
        p = [[sign_test(*counts[k]) for _, _, counts in found] for k in (0, 1)]
        p_holm = [holm(p[0]), holm(p[1])]
        for i, (agent, n, counts) in enumerate(found):
            row = [scene, agent, n]
            for k in (0, 1):
                row += [f"{counts[k][0]} / {counts[k][1]}", f"{p[k][i]:.2g}", f"{p_holm[k][i]:.2g}"]
            rows.append(row)
    return rows
