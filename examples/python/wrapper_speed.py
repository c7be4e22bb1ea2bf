#!/usr/bin/env python3
"""What the action wrappers cost: environment steps per second of auvlab.VectorEnv with random actions,
raw and behind auvlab.wrappers.DiscreteActions and FlatActions, for 8 and 64 environments on 2 threads.

    PYTHONPATH=build/python /usr/bin/python3 examples/python/wrapper_speed.py [--seconds 3] [--envs 8,64]
"""
import argparse
import os
import time

import numpy as np

import auvlab
from auvlab.wrappers import DiscreteActions, FlatActions

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
LONG = {"episode.max_steps": 400}


def rate(envs, actions, seconds):
    envs.reset(seed=1)
    n, start = 0, time.perf_counter()
    while time.perf_counter() - start < seconds:
        envs.step(actions[n % len(actions)])
        n += 1
    return n * envs.num_envs / (time.perf_counter() - start)


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--scene", default=os.path.join(ROOT, "scenes", "tracking_9d.yaml"))
    p.add_argument("--seconds", type=float, default=3.0)
    p.add_argument("--envs", default="8,64")
    args = p.parse_args()
    rng = np.random.default_rng(0)
    for n in (int(x) for x in args.envs.split(",")):
        def make():
            return auvlab.VectorEnv(args.scene, n, LONG, threads=2)
        raw = rate(make(), [(rng.integers(0, 5, n), rng.uniform(-1, 1, (n, 4))) for _ in range(64)], args.seconds)
        disc = rate(DiscreteActions(make()), [rng.integers(0, 13, n) for _ in range(64)], args.seconds)
        flat = rate(FlatActions(make()), [rng.uniform(-1, 1, (n, 9)).astype(np.float32) for _ in range(64)],
                    args.seconds)
        print(f"{n} envs, 2 threads: raw {raw:.0f}, DiscreteActions {disc:.0f} ({disc / raw:.2f}x), "
              f"FlatActions {flat:.0f} ({flat / raw:.2f}x) env steps/s")


if __name__ == "__main__":
    main()
