#!/usr/bin/env python3
"""A CleanRL-style single-file DQN (after cleanrl/dqn.py) on auvlab: N environments of one scene
stepped in C++ by auvlab.VectorEnv, the hybrid action discretized by auvlab.wrappers.DiscreteActions (the
`dqn` plugin's 13 maneuver-parameter pairs), a 2 x 128 Q-network in PyTorch (Debian's python3-torch).
Prints CleanRL's SPS (environment steps per second) and the episodes' returns as they end.

    PYTHONPATH=build/python /usr/bin/python3 examples/python/cleanrl_dqn.py \
        [--scene scenes/tracking_9d.yaml] [--num-envs 8] [--threads 2] [--total-steps 20000] [--seed 1]
        [--max-steps N] [--learning-rate ...] (CleanRL's other options: --help)

The vector env autoresets in Gymnasium's next-step mode: the step after an environment's episode ended
resets it and its transition (reward 0, the reset observation) is not a transition of the task, so it is
not stored.
"""
import argparse
import os
import time

import numpy as np
import torch
import torch.nn as nn
import torch.nn.functional as F

import auvlab
from auvlab.wrappers import DiscreteActions

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


def parse_args():
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--scene", default=os.path.join(ROOT, "scenes", "tracking_9d.yaml"))
    p.add_argument("--num-envs", type=int, default=8)
    p.add_argument("--threads", type=int, default=2)
    p.add_argument("--total-steps", type=int, default=20000, help="environment steps, all envs together")
    p.add_argument("--seed", type=int, default=1)
    p.add_argument("--max-steps", type=int, default=None, help="episode.max_steps (default: the scene's)")
    p.add_argument("--learning-rate", type=float, default=1e-3)
    p.add_argument("--buffer-size", type=int, default=100000)
    p.add_argument("--gamma", type=float, default=0.95)
    p.add_argument("--tau", type=float, default=0.005)
    p.add_argument("--batch-size", type=int, default=64)
    p.add_argument("--start-e", type=float, default=1.0)
    p.add_argument("--end-e", type=float, default=0.05)
    p.add_argument("--exploration-fraction", type=float, default=0.5)
    p.add_argument("--learning-starts", type=int, default=1000)
    p.add_argument("--train-frequency", type=int, default=1, help="vector steps between updates")
    return p.parse_args()


class QNetwork(nn.Module):
    def __init__(self, obs_dim, actions):
        super().__init__()
        self.network = nn.Sequential(nn.Linear(obs_dim, 128), nn.ReLU(), nn.Linear(128, 128), nn.ReLU(),
                                     nn.Linear(128, actions))

    def forward(self, x):
        return self.network(x)


def linear_schedule(start_e, end_e, duration, t):
    return max(end_e, start_e + (end_e - start_e) * t / duration)


class ReplayBuffer:
    def __init__(self, size, obs_dim):
        self.obs = np.zeros((size, obs_dim), np.float32)
        self.next_obs = np.zeros((size, obs_dim), np.float32)
        self.actions = np.zeros(size, np.int64)
        self.rewards = np.zeros(size, np.float32)
        self.dones = np.zeros(size, np.float32)
        self.size, self.pos = 0, 0

    def add(self, obs, next_obs, actions, rewards, dones):
        for row in zip(obs, next_obs, actions, rewards, dones):
            i = self.pos
            self.obs[i], self.next_obs[i], self.actions[i], self.rewards[i], self.dones[i] = row
            self.pos = (i + 1) % len(self.obs)
            self.size = min(self.size + 1, len(self.obs))

    def sample(self, rng, n):
        i = rng.integers(0, self.size, n)
        return (torch.from_numpy(self.obs[i]), torch.from_numpy(self.actions[i]), torch.from_numpy(self.rewards[i]),
                torch.from_numpy(self.next_obs[i]), torch.from_numpy(self.dones[i]))


def main():
    args = parse_args()
    rng = np.random.default_rng(args.seed)
    torch.manual_seed(args.seed)
    torch.set_num_threads(1)
    overrides = {"episode.max_steps": args.max_steps} if args.max_steps else None
    envs = DiscreteActions(auvlab.VectorEnv(args.scene, args.num_envs, overrides, threads=args.threads))
    n_actions, obs_dim = envs.single_action_space.n, envs.single_observation_space.shape[0]
    q_network, target_network = QNetwork(obs_dim, n_actions), QNetwork(obs_dim, n_actions)
    target_network.load_state_dict(q_network.state_dict())
    optimizer = torch.optim.Adam(q_network.parameters(), lr=args.learning_rate)
    rb = ReplayBuffer(args.buffer_size, obs_dim)

    obs, _ = envs.reset(seed=args.seed)
    ended = np.zeros(args.num_envs, bool)  # the next step of these envs is their autoreset
    returns, returns_now = [], np.zeros(args.num_envs)
    start, global_step, iteration = time.time(), 0, 0
    while global_step < args.total_steps:
        epsilon = linear_schedule(args.start_e, args.end_e, args.exploration_fraction * args.total_steps,
                                  global_step)
        with torch.no_grad():
            actions = q_network(torch.from_numpy(obs)).argmax(1).numpy()
        explore = rng.random(args.num_envs) < epsilon
        actions[explore] = rng.integers(0, n_actions, int(explore.sum()))
        next_obs, rewards, terminations, truncations, infos = envs.step(actions)
        global_step += args.num_envs
        iteration += 1

        keep = ~ended  # not an autoreset step
        rb.add(obs[keep], next_obs[keep], actions[keep], rewards[keep], terminations[keep])
        returns_now[keep] += rewards[keep]
        ended = terminations | truncations
        for i in np.flatnonzero(ended):
            returns.append(returns_now[i])
            print(f"global_step={global_step}, episodic_return={returns_now[i]:.2f}, "
                  f"end={infos['termination'][i]}")
            returns_now[i] = 0.0
        obs = next_obs

        if rb.size >= args.learning_starts and iteration % args.train_frequency == 0:
            b_obs, b_actions, b_rewards, b_next, b_dones = rb.sample(rng, args.batch_size)
            with torch.no_grad():
                target_max = target_network(b_next).max(1).values
                td_target = b_rewards + args.gamma * target_max * (1 - b_dones)
            old_val = q_network(b_obs).gather(1, b_actions.unsqueeze(1)).squeeze(1)
            loss = F.mse_loss(td_target, old_val)
            optimizer.zero_grad()
            loss.backward()
            optimizer.step()
            with torch.no_grad():
                for tp, p in zip(target_network.parameters(), q_network.parameters()):
                    tp.mul_(1 - args.tau).add_(p, alpha=args.tau)
    sps = global_step / (time.time() - start)
    recent = returns[-20:]
    print(f"SPS: {sps:.0f} ({global_step} steps, {len(returns)} episodes; mean return of the last "
          f"{len(recent)}: {np.mean(recent) if recent else float('nan'):.2f})")
    envs.close()


if __name__ == "__main__":
    main()
