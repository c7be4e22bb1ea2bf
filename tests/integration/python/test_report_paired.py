"""The report's paired comparisons (tools/report/paired.py): McNemar's exact test and which episodes
pair up. Run by ctest (Python.Pytest) with the other Python tests."""
import math
import os
import sys

import pytest

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "..", "tools", "report"))
import paired  # noqa: E402


def test_sign_test_is_the_two_sided_exact_binomial():
    assert paired.sign_test(0, 0) == 1.0
    assert paired.sign_test(5, 0) == 2 / 32
    assert math.isclose(paired.sign_test(10, 2), 2 * (1 + 12 + 66) / 4096)
    assert paired.sign_test(2, 10) == paired.sign_test(10, 2)
    assert paired.sign_test(6, 6) == 1.0  # capped: the two tails overlap at the centre


def rows(*flags):
    return [{"episode": str(i), "success": s, "collision": c} for i, (s, c) in enumerate(flags)]


class FakeExperiment:
    def __init__(self, cells):
        self.cells = cells
        self.scenes = list(dict.fromkeys(c["scene"] for c in cells))
        self.agents = list(dict.fromkeys(c["agent"] for c in cells))

    def of(self, scene, agent):
        return [c for c in self.cells if c["scene"] == scene and c["agent"] == agent]


def cell(agent, seed, eval_rows, done=True):
    return {"scene": "s", "agent": agent, "seed": seed, "done": done, "eval": eval_rows}


def test_cells_of_their_own_evaluation_seeds_pair_on_the_same_seed_and_episode_only():
    ref = [cell("dhea", 1, rows(("1", "0"), ("1", "0"), ("0", "1"))),
           cell("dhea", 2, rows(("0", "0"), ("1", "0")))]
    other = [cell("greedy", 1, rows(("0", "1"), ("1", "0"), ("1", "0"))),
             cell("greedy", 2, rows(("1", "0"), ("1", "0"))),
             cell("greedy", 3, rows(("1", "0")))]  # no dhea cell of seed 3: no pair
    exp = FakeExperiment(ref + other + [cell("ppo", 1, rows(("0", "0")), done=False)])
    table = paired.paired_rows(exp, "dhea")
    assert len(table) == 1  # the unfinished ppo cell pairs with nothing
    scene, agent, n, success, p_success, holm_success, collision, p_collision, holm_collision = table[0]
    assert (scene, agent, n) == ("s", "greedy", 5)
    # success: only dhea on seed 1 episode 0; only greedy on seed 1 episode 2 and seed 2 episode 0.
    assert success == "1 / 2" and p_success == f"{paired.sign_test(1, 2):.2g}"
    # collision: only greedy on seed 1 episode 0, only dhea on seed 1 episode 2.
    assert collision == "1 / 1" and p_collision == "1"
    assert holm_success == p_success and holm_collision == "1"  # one comparison: nothing to adjust


def test_seeds_sharing_their_episodes_count_each_episode_once_with_the_seeds_mean():
    # One evaluation seed (7) for every cell: three episodes, two dhea seeds, and greedy, deterministic,
    # with the same rows at both seeds. Pairing seed by seed would count 6 pairs and greedy's rows twice.
    def shared(agent, seed, eval_rows):
        return {**cell(agent, seed, eval_rows), "eval_seed": 7}
    ref = [shared("dhea", 1, rows(("1", "0"), ("1", "0"), ("0", "1"))),
           shared("dhea", 2, rows(("1", "0"), ("0", "1"), ("0", "1")))]
    greedy = rows(("0", "1"), ("0", "0"), ("0", "1"))
    other = [shared("greedy", 1, greedy), shared("greedy", 2, greedy)]
    table = paired.paired_rows(FakeExperiment(ref + other), "dhea")
    scene, agent, n, success, p_success, _, collision, p_collision, _ = table[0]
    assert (agent, n) == ("greedy", 3)
    # success, seeds' mean per episode: dhea 1, 0.5, 0 against greedy 0, 0, 0: dhea higher on 2 episodes.
    assert success == "2 / 0" and p_success == f"{paired.sign_test(2, 0):.2g}"
    # collision: dhea 0, 0.5, 1 against greedy 1, 0, 1: dhea lower on episode 0, higher on episode 1.
    assert collision == "1 / 1" and p_collision == "1"
    # The shares: episode 1 ran by two seeds, one of which succeeded.
    assert paired.episode_shares(ref, "success")[(("eval seed", 7), "1")] == 0.5


def test_holm_steps_down_and_stays_monotone():
    assert paired.holm([0.01, 0.04, 0.03]) == pytest.approx([0.03, 0.06, 0.06])
    assert paired.holm([0.5, 0.001]) == pytest.approx([0.5, 0.002])
    assert paired.holm([]) == []
