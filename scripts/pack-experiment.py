#!/usr/bin/env python3
"""Packs an experiment directory's results into one .tar.xz, without what can be rebuilt or is only
needed while a cell runs, so that the results can be kept (or moved) and the experiment continued
elsewhere: unpack the archive where the run directory goes and rerun `auvlab experiment` on it.

Kept: experiment.json and .yaml, and of every finished cell its records (cell.json, log.txt) and its
run directories' files (config.yaml, episodes.csv, summary.json, ...). Left out:
  - what an unfinished cell would redo: its evaluation, and its training unless that finished (the
    cell restarts the stage from the beginning);
  - checkpoints, except the newest of a finished training that an unfinished cell still evaluates (its
    own, or one it shares);
  - evaluation trajectories, except the episode the report draws for each scene and agent (the first
    seed's first successful episode, or its first);
  - lock files, and DIR/report/ (`auvlab report DIR` writes it again).

usage: scripts/pack-experiment.py EXPERIMENT_DIR ARCHIVE.tar.xz
"""
import os
import sys
import tarfile


sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "tools", "report"))
import experiment_files  # noqa: E402  (the report's reading of the directory, without matplotlib)


def needed_checkpoints(exp):
    """The newest checkpoint of each finished training that a cell not yet done still evaluates (its
    own, or one it shares): the checkpoint's folder and the `latest` file naming it."""
    by_id = {c["id"]: c for c in exp.cells}
    keep = set()
    for c in exp.cells:
        if c["done"] or not c["learner"]:
            continue
        owner = by_id[c.get("trains_with", c["id"])]
        latest = os.path.join(owner["path"], "train", "checkpoints", "latest")
        if owner["train_summary"] is not None and os.path.exists(latest):
            keep |= {latest, os.path.join(os.path.dirname(latest), open(latest).read().strip())}
    return keep


def partial_stages(exp):
    """What an unfinished cell restarts, left out: its evaluation, and its training unless finished."""
    skip = set()
    for c in exp.cells:
        if c["done"]:
            continue
        skip |= {os.path.join(c["path"], n) for n in ("eval", "failed.json", "log.txt")}
        if c["train_summary"] is None:
            skip.add(os.path.join(c["path"], "train"))  # for a shared training, the link to the owner's
    return skip


def drawn_trajectories(exp):
    """The trajectory files the report draws (its own choice)."""
    return {path for *_, path in experiment_files.drawn_episodes(exp)}


def main():
    if len(sys.argv) != 3 or not sys.argv[2].endswith(".tar.xz"):
        sys.exit(__doc__.strip().splitlines()[-1])
    root, archive = os.path.abspath(sys.argv[1]), sys.argv[2]
    manifest = os.path.join(root, "experiment.json")
    if not os.path.exists(manifest):
        print(f"{manifest}: not found (not an experiment directory)", file=sys.stderr)
        sys.exit(2)
    exp = experiment_files.Experiment(root)
    checkpoints = needed_checkpoints(exp)
    trajectories = drawn_trajectories(exp)
    skip = partial_stages(exp) | {os.path.join(root, "report")}

    def keep(path):
        if os.path.basename(path) == ".lock" or path in skip:
            return False
        parent = os.path.dirname(path)
        if os.path.basename(parent) == "checkpoints":
            return path in checkpoints
        if os.path.basename(parent) == "trajectories":
            return path in trajectories
        return True

    def add(tar, path):
        if not keep(path):
            return
        tar.add(path, arcname=os.path.relpath(path, os.path.dirname(root)), recursive=False)
        if os.path.isdir(path) and not os.path.islink(path):
            for name in sorted(os.listdir(path)):
                add(tar, os.path.join(path, name))

    tmp = archive + ".tmp"
    with tarfile.open(tmp, "w:xz") as tar:
        add(tar, root)
    os.replace(tmp, archive)
    print(f"{archive}: {os.path.getsize(archive) / 1e6:.1f} MB ({len(checkpoints)} checkpoints, "
          f"{len(trajectories)} trajectories kept)")


if __name__ == "__main__":
    experiment_files.exit_on_bad_input(main)
