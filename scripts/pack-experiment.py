#!/usr/bin/env python3
"""Packs an experiment directory's results into one .tar.xz, without what can be rebuilt or is only
needed while a cell runs, so that the results can be kept (or moved) and the experiment continued
elsewhere: unpack the archive where the run directory goes and rerun `auvlab experiment` on it.

Kept: experiment.json and .yaml, and of every finished cell its records (cell.json, log.txt) and its
run directories' files (config.yaml, episodes.csv, summary.json, ...). Left out:
  - what an unfinished cell would redo: its evaluation, and its training unless that finished (the
    cell restarts the stage from the beginning);
  - checkpoints, except those of a finished training that an unfinished cell still evaluates (its own,
    or one it shares): the newest, for its final evaluation, and ckpt-N for each stage eval-N it has
    not finished;
  - evaluation trajectories, except the episode the report draws for each scene and agent (the first
    seed's first successful episode, or its first);
  - lock files, and DIR/report/ (`auvlab report DIR` writes it again).

What is finished is decided once, from the directory as it is when packing begins: a cell or stage
that finishes while the archive is written (the grid may go on running) is packed as unfinished, all
of its new files left out, so the archive never holds a cell marked done without its records.

usage: scripts/pack-experiment.py EXPERIMENT_DIR ARCHIVE.tar.xz
"""
import os
import sys
import tarfile


sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "tools", "report"))
import experiment_files  # noqa: E402  (the report's reading of the directory, without matplotlib)


def needed_checkpoints(exp):
    """The checkpoints of each finished training that a cell not yet done still evaluates (its own, or
    one it shares): for its final evaluation the newest, with the `latest` file naming it, and for each
    stage eval-N it has not finished, ckpt-N (the training's checkpoint after N episodes)."""
    by_id = {c["id"]: c for c in exp.cells}
    budgets = [int(n) for n in exp.grid.get("eval_at", []) if isinstance(n, (int, float)) and n == int(n)]
    keep = set()
    for c in exp.cells:
        if c["done"] or not c["learner"]:
            continue
        owner = by_id[c.get("trains_with", c["id"])]
        folder = os.path.join(owner["path"], "train", "checkpoints")
        if owner["train_summary"] is None:
            continue
        keep |= {p for p in (os.path.join(folder, f"ckpt-{n:06d}") for n in budgets if n not in c["stages"])
                 if os.path.isdir(p)}
        latest = os.path.join(folder, "latest")
        if os.path.exists(latest):
            keep |= {latest, os.path.join(folder, open(latest).read().strip())}
    return keep


class Unfinished:
    """What an unfinished cell restarts, left out: its evaluation, its record (cell.json, log.txt,
    failed.json), each intermediate evaluation that had not finished, and its training unless that had
    finished, each as of the snapshot `exp` (files that appear later are left out too)."""

    RESTARTED = ("cell.json", "eval", "failed.json", "log.txt")

    def __init__(self, exp):
        self.cells = {c["path"]: c for c in exp.cells if not c["done"]}

    def leaves_out(self, path):
        c = self.cells.get(os.path.dirname(path))
        if c is None:
            return False
        name = os.path.basename(path)
        stage = experiment_files.STAGE.fullmatch(name)
        return (name in self.RESTARTED or (stage is not None and int(stage.group(1)) not in c["stages"]) or
                (name == "train" and c["train_summary"] is None))  # for a shared training, the link


def drawn_trajectories(exp):
    """The trajectory files the report draws (its own choice)."""
    return {path for *_, path in experiment_files.drawn_episodes(exp)}


def plan(root):
    """The snapshot of ROOT: keep(path), whether a path goes into the archive, and how many checkpoints
    and trajectories it keeps."""
    exp = experiment_files.Experiment(root)
    checkpoints = needed_checkpoints(exp)
    trajectories = drawn_trajectories(exp)
    unfinished = Unfinished(exp)
    report = os.path.join(root, "report")

    def keep(path):
        if os.path.basename(path) == ".lock" or path == report or unfinished.leaves_out(path):
            return False
        parent = os.path.dirname(path)
        if os.path.basename(parent) == "checkpoints":
            return path in checkpoints
        if os.path.basename(parent) == "trajectories":
            return path in trajectories
        return True

    return keep, len(checkpoints), len(trajectories)


def write(root, archive, keep):
    """ROOT's kept files into ARCHIVE (written beside it and renamed, so a stopped pack leaves no
    half-written archive under ARCHIVE's name)."""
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


def main():
    if len(sys.argv) != 3 or not sys.argv[2].endswith(".tar.xz"):
        sys.exit(__doc__.strip().splitlines()[-1])
    root, archive = os.path.abspath(sys.argv[1]), sys.argv[2]
    manifest = os.path.join(root, "experiment.json")
    if not os.path.exists(manifest):
        print(f"{manifest}: not found (not an experiment directory)", file=sys.stderr)
        sys.exit(2)
    keep, checkpoints, trajectories = plan(root)
    write(root, archive, keep)
    print(f"{archive}: {os.path.getsize(archive) / 1e6:.1f} MB ({checkpoints} checkpoints, "
          f"{trajectories} trajectories kept)")


if __name__ == "__main__":
    experiment_files.exit_on_bad_input(main)
