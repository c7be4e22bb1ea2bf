#!/usr/bin/python3
"""The C++ DHEA-MECD learner against its Python peer (dhea_mecd_peer.py) in one run: the greedy action
(batch 1) and the training update (batch 64, one thread) per preset, the C++ figures the median of
bench_learner's repetitions, and the ratio Python / C++ (how many times faster the C++ learner is).

    OPENBLAS_NUM_THREADS=1 /usr/bin/python3 bench/peer/compare.py [BUILD_DIR]
"""
import json
import os
import re
import subprocess
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))


def cpp_medians(build):
    out = subprocess.run([os.path.join(build, "bin", "bench_learner"),
                          "--benchmark_filter=BM_GreedyAction/|BM_TrainingUpdate/[0-9]+/1$",
                          "--benchmark_repetitions=5", "--benchmark_format=json"],
                         check=True, capture_output=True, text=True).stdout
    medians = {}
    for b in json.loads(out)["benchmarks"]:
        m = re.match(r"BM_(GreedyAction|TrainingUpdate)/(\d+)(?:/1)?_median$", b["name"])
        if m:
            scale = {"ns": 1e-6, "us": 1e-3, "ms": 1.0}[b["time_unit"]]
            key = "action_ms" if m.group(1) == "GreedyAction" else "update_ms"
            medians.setdefault(m.group(2), {})[key] = b["real_time"] * scale
    return medians


def main():
    build = sys.argv[1] if len(sys.argv) > 1 else os.path.join(ROOT, "build")
    cpp = cpp_medians(build)
    peer = json.loads(subprocess.run([sys.executable, os.path.join(HERE, "dhea_mecd_peer.py"), "--json"],
                                     check=True, capture_output=True, text=True).stdout)
    print("DHEA-MECD, C++ plugin against Python PyTorch %s (medians, one thread; ratio = Python / C++)"
          % peer["torch"])
    print("preset  action_ms C++  Python  ratio   update_ms C++  Python  ratio")
    for preset, p in peer["presets"].items():
        c = cpp.get(preset, {})
        if "action_ms" not in c or "update_ms" not in c:
            print("%6s  (no C++ figure)" % preset)
            continue
        print("%6s  %13.3f  %6.3f  %5.2fx  %13.3f  %6.3f  %5.2fx" % (
            preset, c["action_ms"], p["action_ms"], p["action_ms"] / c["action_ms"],
            c["update_ms"], p["update_ms"], p["update_ms"] / c["update_ms"]))


if __name__ == "__main__":
    main()
