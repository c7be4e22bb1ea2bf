#!/usr/bin/python3
"""What a user would otherwise write: a CleanRL-style DQN training loop in plain Python PyTorch over the
`auvlab.Env` binding, with the algorithm and settings of the C++ `dqn` plugin (learners/baselines/dqn.cpp:
13 maneuver-parameter pairs, a 2 x 128 ReLU Q-network, double-Q n-step (3) targets, Huber loss, Adam 1e-3,
gradient norm 1, soft targets 0.005, uniform replay of 200,000, warm-up 1,000, one update of batch 64 per
environment step, epsilon decayed per step). Prints its environment steps per second next to
`auvlab train --agent dqn` on the same scene, seed and episodes (its summary's env_steps_per_second), and
the ratio. One torch thread on both sides.

    PYTHONPATH=build/python OPENBLAS_NUM_THREADS=1 /usr/bin/python3 bench/peer/dqn_loop.py [SCENE] [EPISODES]

AUVLAB_BINARY names the binary (default build/bin/auvlab). `--json` prints one JSON object instead.
"""
import json
import math
import os
import subprocess
import sys
import tempfile
import time
from collections import deque

import numpy as np
import torch
import torch.nn as nn
import torch.nn.functional as F

import auvlab

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
SEED = 1
# The C++ plugin's action table (learners/baselines/hybrid_codec.h): (maneuver, parameter index, value).
TABLE = ([(0, 0, c) for c in (1.0, 0.5)] + [(1, 1, c) for c in (-1.0, -0.4, 0.4, 1.0)] +
         [(2, 2, c) for c in (-1.0, -0.4, 0.4, 1.0)] + [(3, 3, c) for c in (0.0, 1.0)] + [(4, -1, 0.0)])
HIDDEN, LR, GAMMA, N_STEP, TAU, BATCH, CAPACITY, WARMUP, GRAD_CLIP = 128, 1e-3, 0.95, 3, 0.005, 64, 200_000, 1000, 1.0
EPS_START, EPS_MIN, EPS_DECAY = 1.0, 0.05, 2e-4


def hybrid(index):
    d, k, c = TABLE[index]
    params = np.zeros(4, dtype=np.float32)
    if k >= 0:
        params[k] = c
    return d, params


def q_network(obs_dim):
    return nn.Sequential(nn.Linear(obs_dim, HIDDEN), nn.ReLU(), nn.Linear(HIDDEN, HIDDEN), nn.ReLU(),
                         nn.Linear(HIDDEN, len(TABLE)))


class Replay:
    """Uniform replay of n-step transitions in numpy arrays, as CleanRL's ReplayBuffer holds them."""

    def __init__(self, obs_dim):
        self.s = np.zeros((CAPACITY, obs_dim), np.float32)
        self.s2 = np.zeros((CAPACITY, obs_dim), np.float32)
        self.a = np.zeros(CAPACITY, np.int64)
        self.r = np.zeros(CAPACITY, np.float32)
        self.discount = np.zeros(CAPACITY, np.float32)
        self.size = self.next = 0

    def add(self, s, a, r, s2, discount):
        i = self.next
        self.s[i], self.a[i], self.r[i], self.s2[i], self.discount[i] = s, a, r, s2, discount
        self.next = (i + 1) % CAPACITY
        self.size = min(self.size + 1, CAPACITY)

    def sample(self, rng):
        i = rng.integers(0, self.size, BATCH)
        return (torch.from_numpy(self.s[i]), torch.from_numpy(self.a[i]), torch.from_numpy(self.r[i]),
                torch.from_numpy(self.s2[i]), torch.from_numpy(self.discount[i]))


def train(scene, episodes):
    torch.manual_seed(SEED)
    rng = np.random.default_rng(SEED)
    env = auvlab.Env(scene)
    obs_dim = env.observation_space.shape[0]
    q, target = q_network(obs_dim), q_network(obs_dim)
    target.load_state_dict(q.state_dict())
    opt = torch.optim.Adam(q.parameters(), lr=LR)
    replay = Replay(obs_dim)
    steps = 0
    start = time.perf_counter()
    for episode in range(episodes):
        obs, _ = env.reset(seed=auvlab.episode_seed(SEED, episode))
        pending = deque()  # the last n (s, a, r) for the n-step return
        done = False
        while not done:
            epsilon = EPS_MIN + (EPS_START - EPS_MIN) * math.exp(-EPS_DECAY * steps)
            if rng.random() < epsilon:
                a = int(rng.integers(len(TABLE)))
            else:
                with torch.no_grad():
                    a = int(q(torch.from_numpy(obs).unsqueeze(0)).argmax(1).item())
            obs2, reward, terminated, truncated, _ = env.step(hybrid(a))
            steps += 1
            done = terminated or truncated
            pending.append((obs, a, reward))
            while pending and (len(pending) == N_STEP or done):
                ret = sum(r * GAMMA**k for k, (_, _, r) in enumerate(pending))
                s0, a0, _ = pending.popleft()
                replay.add(s0, a0, ret, obs2, 0.0 if terminated else GAMMA ** (len(pending) + 1))
            obs = obs2
            if replay.size >= WARMUP:
                update(q, target, opt, replay.sample(rng))
    return steps, time.perf_counter() - start


def update(q, target, opt, batch):
    s, a, r, s2, discount = batch
    with torch.no_grad():
        best = q(s2).argmax(1, keepdim=True)  # double Q: the online network picks
        y = r + discount * target(s2).gather(1, best).squeeze(1)
    value = q(s).gather(1, a.unsqueeze(1)).squeeze(1)
    loss = F.smooth_l1_loss(value, y)
    opt.zero_grad()
    loss.backward()
    nn.utils.clip_grad_norm_(q.parameters(), GRAD_CLIP)
    opt.step()
    with torch.no_grad():
        for p, tp in zip(q.parameters(), target.parameters()):
            tp.mul_(1 - TAU).add_(p, alpha=TAU)


def cpp_rate(scene, episodes):
    binary = os.environ.get("AUVLAB_BINARY", os.path.join(ROOT, "build", "bin", "auvlab"))
    with tempfile.TemporaryDirectory() as out:
        subprocess.run([binary, "train", scene, "--agent", "dqn", "--episodes", str(episodes), "--seed", str(SEED),
                        "--out", os.path.join(out, "run"), "--quiet", "--checkpoint-every", str(episodes)],
                       check=True, stdout=subprocess.DEVNULL)
        with open(os.path.join(out, "run", "summary.json")) as f:
            return json.load(f)["env_steps_per_second"]


def main():
    args = [a for a in sys.argv[1:] if a != "--json"]
    scene = args[0] if args else os.path.join(ROOT, "scenes", "tracking_9d.yaml")
    episodes = int(args[1]) if len(args) > 1 else 20
    torch.set_num_threads(1)
    steps, seconds = train(scene, episodes)
    python_rate = steps / seconds
    cpp = cpp_rate(scene, episodes)
    result = {"scene": scene, "episodes": episodes, "python_env_steps": steps,
              "python_env_steps_per_s": python_rate, "cpp_env_steps_per_s": cpp, "ratio": cpp / python_rate,
              "torch": torch.__version__}
    if "--json" in sys.argv:
        print(json.dumps(result))
    else:
        print("DQN, one update of batch 64 per step, %d episodes of %s:" % (episodes, os.path.basename(scene)))
        print("  plain Python PyTorch over auvlab.Env: %8.1f env steps/s (%d steps)" % (python_rate, steps))
        print("  auvlab train --agent dqn:             %8.1f env steps/s" % cpp)
        print("  ratio (C++ / Python):                 %8.2fx" % (cpp / python_rate))


if __name__ == "__main__":
    main()
