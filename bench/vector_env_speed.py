#!/usr/bin/python3
"""Environment steps per second of auvlab.VectorEnv (1 and 2 threads) against a Python loop over single
auvlab.Env, for two builds of the Python module (OLD and NEW) measured interleaved, and the table the
speed record needs. Each build runs in its own worker process (its module on PYTHONPATH), created once.
A repetition gives every way and build SECONDS, made of slices of --slice seconds taken in turn (every
way of old, new, then of new, old, ...), so that the ratios of a repetition (a VectorEnv to the Python
loop, new to old) compare steps made under the same load of the host, whose speed here changes within
seconds. A measurement of T threads runs with the
process pinned to the first T cores this process may use (the loop and 1 thread: the first core);
the environments are built once per worker and kept (episodes go on, with next-step autoreset).

    flock /tmp/auvlab-build.lock /usr/bin/python3 bench/vector_env_speed.py \\
        --old /work/main/build/python --new build/python [--envs 8,64] [--threads 1,2] \\
        [--seconds 1.5] [--slice 0.25] [--repetitions 5] [--scene scenes/tracking_9d.yaml]

Printed: per build and way, the median steps/s over the repetitions and their range; each repetition's
ratio of a VectorEnv to the same build's Python loop of that repetition (median and range), and of new
to old (median and range); then the CPU time per step (the process's, all threads), which waiting for
a busy core does not inflate.
"""
import argparse
import json
import os
import statistics
import subprocess
import sys
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


# --- the worker: one build's module ------------------------------------------------------------------
def worker():
    import importlib.util

    spec = importlib.util.spec_from_file_location(
        "vector_speed", os.path.join(ROOT, "examples", "python", "vector_speed.py"))
    example = importlib.util.module_from_spec(spec)  # the example's loops: what a user writes
    spec.loader.exec_module(example)  # imports this worker's auvlab (its build on PYTHONPATH)
    auvlab = example.auvlab

    cores = sorted(os.sched_getaffinity(0))
    built = {}

    print(json.dumps({"module": os.path.dirname(auvlab.__file__), "cores": cores}), flush=True)
    for line in sys.stdin:
        q = json.loads(line)
        threads = q["threads"] or 1
        os.sched_setaffinity(0, cores[:threads])  # before building: the pool's threads inherit it
        key = (q["envs"], q["threads"])
        if key not in built:
            built[key] = (example.loop_batch(q["scene"], q["envs"]) if q["threads"] == 0
                          else example.vector_batch(q["scene"], q["envs"], q["threads"]))
        batch = built[key]
        for k in range(5):  # warm: caches, the pool's threads awake
            batch(k)
        batches, start, cpu = 0, time.perf_counter(), time.process_time()
        while time.perf_counter() - start < q["seconds"]:
            batch(batches)
            batches += 1
        steps = batches * q["envs"]
        print(json.dumps({"steps": steps, "seconds": time.perf_counter() - start,
                          "cpu_seconds": time.process_time() - cpu}), flush=True)


# --- the driver ---------------------------------------------------------------------------------------
class Build:
    def __init__(self, name, python_dir):
        env = dict(os.environ, PYTHONPATH=os.path.abspath(python_dir), OPENBLAS_NUM_THREADS="1",
                   PYTHONDONTWRITEBYTECODE="1")
        self.name = name
        self.proc = subprocess.Popen([sys.executable, os.path.abspath(__file__), "--worker"], env=env,
                                     stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True)
        self.info = json.loads(self.proc.stdout.readline())

    def measure(self, **query):
        self.proc.stdin.write(json.dumps(query) + "\n")
        self.proc.stdin.flush()
        line = self.proc.stdout.readline()
        if not line:
            sys.exit(f"the {self.name} worker ended (its error above)")
        return json.loads(line)

    def close(self):
        self.proc.stdin.close()
        self.proc.wait()


def spread(values, fmt):
    return f"{fmt(statistics.median(values))} [{fmt(min(values))}-{fmt(max(values))}]"


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--old", help="the old build's python folder (BUILD/python)")
    p.add_argument("--new", help="the new build's python folder")
    p.add_argument("--scene", default=os.path.join(ROOT, "scenes", "tracking_9d.yaml"))
    p.add_argument("--envs", default="8,64")
    p.add_argument("--threads", default="1,2")
    p.add_argument("--seconds", type=float, default=1.5)
    p.add_argument("--repetitions", type=int, default=5)
    p.add_argument("--slice", type=float, default=0.25,
                   help="a repetition's SECONDS per way and build are made of slices this long, every way and build "
                        "in turn, so that its ratios compare steps made under the same load of the host")
    p.add_argument("--worker", action="store_true", help=argparse.SUPPRESS)
    a = p.parse_args()
    if a.worker:
        return worker()
    if not (a.old and a.new):
        p.error("--old and --new name the two builds' python folders")
    builds = [Build("old", a.old), Build("new", a.new)]
    envs = [int(x) for x in a.envs.split(",")]
    ways = [0] + [int(x) for x in a.threads.split(",")]  # 0: the Python loop
    print(f"scene {os.path.basename(a.scene)}; {a.repetitions} repetitions of {a.seconds} s per measurement; "
          f"cores {builds[0].info['cores']}; load average {os.getloadavg()[0]:.2f} at the start")
    for b in builds:
        print(f"  {b.name}: {b.info['module']}")
    rates, cpu = {}, {}  # (build, envs, way) -> [steps/s], [CPU us per step (all threads)] per repetition
    slices = max(1, round(a.seconds / a.slice))
    for r in range(a.repetitions):
        for n in envs:
            total = {}  # (build, way) -> [steps, seconds, CPU seconds] over the repetition's slices
            for i in range(slices):  # every way and build in turn, slice by slice
                for way in ways:
                    for b in builds if (r + i) % 2 == 0 else builds[::-1]:
                        m = b.measure(scene=a.scene, envs=n, threads=way, seconds=a.seconds / slices)
                        t = total.setdefault((b.name, way), [0, 0.0, 0.0])
                        t[0], t[1], t[2] = t[0] + m["steps"], t[1] + m["seconds"], t[2] + m["cpu_seconds"]
            for (build, way), (steps, seconds, cpu_seconds) in total.items():
                rates.setdefault((build, n, way), []).append(steps / seconds)
                cpu.setdefault((build, n, way), []).append(1e6 * cpu_seconds / steps)
    print(f"load average {os.getloadavg()[0]:.2f} at the end\n")
    for b in builds:
        b.close()

    name = {0: "Python loop"} | {t: f"VectorEnv, {t} thread{'s' * (t > 1)}" for t in ways[1:]}
    k = lambda v: f"{v / 1000:.1f}k"  # noqa: E731
    x = lambda v: f"{v:.2f}x"  # noqa: E731
    print("| envs | way | old steps/s | new steps/s | new / old | old / its loop | new / its loop |")
    print("|---|---|---|---|---|---|---|")
    for n in envs:
        for way in ways:
            old, new = rates[("old", n, way)], rates[("new", n, way)]
            row = [str(n), name[way], spread(old, k), spread(new, k), spread([b / a for a, b in zip(old, new)], x)]
            for build, values in (("old", old), ("new", new)):
                loop = rates[(build, n, 0)]
                row.append("" if way == 0 else spread([v / lp for v, lp in zip(values, loop)], x))
            print("| " + " | ".join(row) + " |")
    print("\nCPU time per environment step (the process's, all its threads; waiting for a core is not in it)")
    print("| envs | way | old CPU us/step | new CPU us/step | new / old |")
    print("|---|---|---|---|---|")
    u = lambda v: f"{v:.1f}"  # noqa: E731
    for n in envs:
        for way in ways:
            old, new = cpu[("old", n, way)], cpu[("new", n, way)]
            print(f"| {n} | {name[way]} | {spread(old, u)} | {spread(new, u)} | "
                  f"{spread([b / a for a, b in zip(old, new)], x)} |")


if __name__ == "__main__":
    main()
