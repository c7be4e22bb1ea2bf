#!/usr/bin/env python3
"""auvlab as a Gymnasium user meets it: seeded episodes of sampled actions, a top-down picture of the
last one written as a PNG, and the same episodes run in worker processes started with the spawn context
(each worker gets a pickled env). No gymnasium needed.

    PYTHONPATH=build/python /usr/bin/python3 examples/python/gym_style.py \
        [--scene scenes/tracking_9d.yaml] [--episodes 4] [--max-steps 200] [--workers 2] [--png last.png]
"""
import argparse
import multiprocessing
import os
import struct
import zlib

import numpy as np

import auvlab

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


def write_png(path, rgb):
    """An H x W x 3 uint8 array as a PNG file (numpy and zlib only)."""
    h, w, _ = rgb.shape
    raw = b"".join(b"\x00" + rgb[row].tobytes() for row in range(h))

    def chunk(kind, data):
        return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data) & 0xFFFFFFFF)

    with open(path, "wb") as f:
        f.write(b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, 8, 2, 0, 0, 0))
                + chunk(b"IDAT", zlib.compress(raw)) + chunk(b"IEND", b""))


def episode(env, seed):
    """One episode of actions sampled from the env's action space seeded with SEED: (return, steps,
    termination)."""
    env.action_space.seed(seed)
    obs, info = env.reset(seed=seed)
    assert obs in env.observation_space
    total, steps = 0.0, 0
    while True:
        obs, reward, terminated, truncated, info = env.step(env.action_space.sample())
        total += reward
        steps += 1
        if terminated or truncated:
            return round(total, 6), steps, info["termination"]


def worker(args):
    env, seed = args  # env arrived pickled: its scene file, overrides, options and seed state
    with env:
        return episode(env, seed)


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--scene", default=os.path.join(ROOT, "scenes", "tracking_9d.yaml"))
    p.add_argument("--episodes", type=int, default=4)
    p.add_argument("--max-steps", type=int, default=200)
    p.add_argument("--workers", type=int, default=2)
    p.add_argument("--png", default="last_episode.png")
    a = p.parse_args()

    seeds = [auvlab.episode_seed(1, i) for i in range(a.episodes)]  # the seeds of `auvlab run --seed 1`
    with auvlab.Env(a.scene, {"episode.max_steps": a.max_steps}, render_mode="rgb_array") as env:
        print(env, env.observation_space, env.action_space, sep="\n  ")
        serial = [episode(env, s) for s in seeds]
        for i, (ret, steps, end) in enumerate(serial):
            print(f"episode {i}: return {ret:.3f} in {steps} steps, {end}")
        frame = env.render()
        write_png(a.png, frame)
        print(f"wrote {a.png} ({frame.shape[1]} x {frame.shape[0]})")

        if a.workers > 0:
            with multiprocessing.get_context("spawn").Pool(a.workers) as pool:
                parallel = pool.map(worker, [(env, s) for s in seeds])
            assert parallel == serial, (parallel, serial)
            print(f"{a.workers} spawned workers, each with a pickled env: the same {len(seeds)} episodes")


if __name__ == "__main__":
    main()
