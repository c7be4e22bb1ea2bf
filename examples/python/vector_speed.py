#!/usr/bin/env python3
"""Environment steps per second of N environments of one scene, four ways (issue 43 item 4's comparison):
a Python loop over N auvlab.Env; auvlab.VectorEnv on 1 and on 2 threads (stepped in C++, the GIL
released); and a process-based vector env, WORKERS spawned processes each given pickled auvlab.Env
objects and stepping its share per batch (what Gymnasium's AsyncVectorEnv does, without gymnasium).

    PYTHONPATH=build/python /usr/bin/python3 examples/python/vector_speed.py [--scene S] [--envs 8,64]
        [--seconds 2] [--workers 2]
"""
import argparse
import multiprocessing
import os
import time

import numpy as np

import auvlab

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
LONG = {"episode.max_steps": 400}


def actions(n, k=64, seed=0):
    rng = np.random.default_rng(seed)
    return [(rng.integers(0, 5, n), rng.uniform(-1, 1, (n, 4))) for _ in range(k)]


def timed(step_batch, n, seconds):
    batches, start = 0, time.perf_counter()
    while time.perf_counter() - start < seconds:
        step_batch(batches)
        batches += 1
    return batches * n / (time.perf_counter() - start)


def loop_batch(scene, n):
    """A function stepping N single environments once each, in a Python loop (what a user writes)."""
    envs = [auvlab.Env(scene, LONG) for _ in range(n)]
    for i, e in enumerate(envs):
        e.reset(seed=i)
    acts = actions(n)

    def batch(k):
        d, c = acts[k % len(acts)]
        for i, e in enumerate(envs):
            _, _, term, trunc, _ = e.step((int(d[i]), c[i]))
            if term or trunc:
                e.reset()
    return batch


def vector_batch(scene, n, threads):
    """A function stepping an auvlab.VectorEnv of N environments once (its C++ threads)."""
    v = auvlab.VectorEnv(scene, n, LONG, threads=threads)
    v.reset(seed=0)
    acts = actions(n)
    return lambda k: v.step(acts[k % len(acts)])


def python_loop(scene, n, seconds):
    return timed(loop_batch(scene, n), n, seconds)


def vector(scene, n, threads, seconds):
    return timed(vector_batch(scene, n, threads), n, seconds)


def worker(conn, envs):
    for i, e in enumerate(envs):
        e.reset(seed=i)
    while True:
        msg = conn.recv()
        if msg is None:
            return
        d, c = msg
        out = []
        for i, e in enumerate(envs):
            obs, r, term, trunc, _ = e.step((int(d[i]), c[i]))
            if term or trunc:
                obs, _ = e.reset()
            out.append((obs, r, term, trunc))
        conn.send(out)


def processes(scene, n, workers, seconds):
    ctx = multiprocessing.get_context("spawn")
    shares = np.array_split(np.arange(n), workers)
    pipes, procs = [], []
    for share in shares:
        parent, child = ctx.Pipe()
        p = ctx.Process(target=worker, args=(child, [auvlab.Env(scene, LONG) for _ in share]), daemon=True)
        p.start()
        pipes.append(parent)
        procs.append(p)
    acts = actions(n)

    def batch(k):
        d, c = acts[k % len(acts)]
        for conn, share in zip(pipes, shares):
            conn.send((d[share], c[share]))
        for conn in pipes:
            conn.recv()
    batch(0)  # the workers have started
    rate = timed(batch, n, seconds)
    for conn, p in zip(pipes, procs):
        conn.send(None)
        p.join()
    return rate


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--scene", default=os.path.join(ROOT, "scenes", "tracking_9d.yaml"))
    p.add_argument("--envs", default="8,64")
    p.add_argument("--seconds", type=float, default=2.0)
    p.add_argument("--workers", type=int, default=2)
    a = p.parse_args()
    print(f"scene {os.path.basename(a.scene)}, {os.cpu_count()} cpus, steps/s over {a.seconds} s each")
    for n in (int(x) for x in a.envs.split(",")):
        loop = python_loop(a.scene, n, a.seconds)
        v1 = vector(a.scene, n, 1, a.seconds)
        v2 = vector(a.scene, n, 2, a.seconds)
        proc = processes(a.scene, n, a.workers, a.seconds)
        print(f"{n:3d} envs: python loop {loop:8.0f} | VectorEnv 1 thread {v1:8.0f} ({v1 / loop:.2f}x) | "
              f"2 threads {v2:8.0f} ({v2 / loop:.2f}x) | {a.workers} processes {proc:8.0f} ({proc / loop:.2f}x)")


if __name__ == "__main__":
    main()
