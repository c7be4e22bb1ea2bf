#!/usr/bin/python3
"""Steps per second of a random-action loop through the Python module against the same loop in C++
(`auvlab run --agent random`, whose env_steps_per_second times the same environment steps), and the
Python overhead per step. Usage: PYTHONPATH=build/python bench/python_step.py [SCENE] [EPISODES]"""
import json
import os
import subprocess
import sys
import tempfile
import time

import numpy as np

import auvlab

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
scene = sys.argv[1] if len(sys.argv) > 1 else os.path.join(ROOT, "scenes", "tracking_9d.yaml")
episodes = int(sys.argv[2]) if len(sys.argv) > 2 else 20
binary = os.environ.get("AUVLAB_BINARY", os.path.join(ROOT, "build", "bin", "auvlab"))

env = auvlab.Env(scene)
rng = np.random.default_rng(1)
actions = [(int(rng.integers(5)), rng.uniform(-1, 1, 4)) for _ in range(4096)]
steps = 0
start = time.perf_counter()
for i in range(episodes):
    env.reset(seed=auvlab.episode_seed(1, i))
    done = False
    while not done:
        _, _, terminated, truncated, _ = env.step(actions[steps % len(actions)])
        steps += 1
        done = terminated or truncated
python_rate = steps / (time.perf_counter() - start)

with tempfile.TemporaryDirectory() as tmp:
    subprocess.run([binary, "run", scene, "--agent", "random", "--episodes", str(episodes), "--seed", "1",
                    "--out", os.path.join(tmp, "run"), "--no-trajectories", "--quiet"], check=True,
                   capture_output=True)
    with open(os.path.join(tmp, "run", "summary.json")) as f:
        cpp_rate = json.load(f)["env_steps_per_second"]

print(f"scene {os.path.basename(scene)}, {episodes} episodes of random actions")
print(f"python loop: {python_rate:.0f} steps/s ({steps} steps)")
print(f"c++ loop (auvlab run --agent random): {cpp_rate:.0f} steps/s")
print(f"python overhead per step: {1e6 * (1 / python_rate - 1 / cpp_rate):.1f} us")
