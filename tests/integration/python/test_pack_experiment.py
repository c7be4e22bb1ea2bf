"""scripts/pack-experiment.py while the grid goes on running: what is finished is decided once, when
packing begins, so a cell that finishes while the archive is written is packed as unfinished, never
as a cell marked done without its records. Run by ctest (Python.Pytest) against the built binary."""
import importlib.util
import json
import os
import shutil
import subprocess
import tarfile

import pytest

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__)))))
BINARY = os.environ.get("AUVLAB_BINARY", os.path.join(ROOT, "build", "bin", "auvlab"))


def load_script():
    spec = importlib.util.spec_from_file_location("pack_experiment",
                                                  os.path.join(ROOT, "scripts", "pack-experiment.py"))
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


pack = load_script()


@pytest.fixture
def run(tmp_path):
    """A finished grid of greedy pursuit on learning_basic, two seeds; seed 2's cell then made
    unfinished as a stopped grid leaves it (its record and evaluation gone)."""
    grid = tmp_path / "grid.yaml"
    grid.write_text("seeds: [1, 2]\nscenes:\n  - {file: %s}\nagents:\n  - {name: greedy}\n"
                    % os.path.join(ROOT, "scenes", "learning_basic.yaml"))
    out = tmp_path / "run"
    subprocess.run([BINARY, "experiment", str(grid), "--out", str(out), "--quiet"], check=True,
                   capture_output=True)
    cell = out / "cells" / "learning_basic" / "greedy" / "seed-2"
    saved = tmp_path / "saved"
    shutil.copytree(cell, saved)
    for name in ("cell.json", "eval", "log.txt"):
        path = cell / name
        shutil.rmtree(path) if path.is_dir() else path.unlink()
    return out, cell, saved


def members(archive):
    with tarfile.open(archive) as tar:
        return {m.name for m in tar.getmembers()}


def test_a_cell_that_finishes_while_the_archive_is_written_is_packed_as_unfinished(run, tmp_path):
    out, cell, saved = run
    keep, _, _ = pack.plan(str(out))
    # The cell finishes after the snapshot and before the archive is written: its record, its
    # evaluation and an intermediate evaluation appear.
    for name in ("cell.json", "eval", "log.txt"):
        src = saved / name
        shutil.copytree(src, cell / name) if src.is_dir() else shutil.copy(src, cell / name)
    shutil.copytree(saved / "eval", cell / "eval-5")
    archive = tmp_path / "a.tar.xz"
    pack.write(str(out), str(archive), keep)
    names = members(archive)
    seed2 = "run/cells/learning_basic/greedy/seed-2"
    assert not any(n.startswith(seed2 + "/") for n in names), sorted(n for n in names if seed2 in n)
    seed1 = "run/cells/learning_basic/greedy/seed-1"
    assert {seed1 + "/cell.json", seed1 + "/eval/episodes.csv", seed1 + "/eval/summary.json"} <= names


def test_every_cell_the_archive_marks_done_has_its_evaluation(run, tmp_path):
    out, cell, saved = run
    shutil.copy(saved / "cell.json", cell / "cell.json")  # done as of the snapshot, its eval restored below
    shutil.copytree(saved / "eval", cell / "eval")
    archive = tmp_path / "b.tar.xz"
    pack.write(str(out), str(archive), pack.plan(str(out))[0])
    names = members(archive)
    done = [n for n in names if n.endswith("/cell.json")]
    assert len(done) == 2
    for n in done:
        assert os.path.dirname(n) + "/eval/summary.json" in names, n
    with tarfile.open(archive) as tar:
        record = json.load(tar.extractfile("run/cells/learning_basic/greedy/seed-2/cell.json"))
    assert record["status"] == "done"


def test_a_cell_sharing_a_finished_training_continues_from_the_pack_with_the_checkpoints_of_its_stages(tmp_path):
    # DHEA-MECD alone and under the supervisor share one training (4 episodes, a stage evaluation after
    # 2). Packed with the supervised cell not run (removed), the pack keeps the training's checkpoint after 2
    # episodes (its eval-2 loads it) and the newest (its final evaluation), and the copy finishes it.
    learner = "name: dhea_mecd, params: {warmup_steps: 40, batch_size: 16, buffer_size: 2000}"
    grid = tmp_path / "grid.yaml"
    grid.write_text(
        "train_seeds: [1]\neval_seed: 700001\ntrain_episodes: 4\neval_episodes: 2\neval_at: [2]\n"
        "checkpoint_every: 1\nscenes:\n  - {file: %s, label: s, set: {episode.max_steps: 40}}\nagents:\n"
        "  - {%s}\n  - {label: dhea_sup, supervisor: rrtconnect, %s}\n"
        % (os.path.join(ROOT, "scenes", "learning_basic.yaml"), learner, learner))
    out = tmp_path / "run"
    subprocess.run([BINARY, "experiment", str(grid), "--out", str(out), "--quiet"], check=True,
                   capture_output=True)
    shutil.rmtree(out / "cells" / "s" / "dhea_sup")  # as if it had not run yet
    archive = tmp_path / "a.tar.xz"
    pack.write(str(out), str(archive), pack.plan(str(out))[0])
    checkpoints = "run/cells/s/dhea_mecd/seed-1/train/checkpoints/"
    kept = {n[len(checkpoints):].split("/")[0] for n in members(archive) if n.startswith(checkpoints)}
    assert kept == {"ckpt-000002", "ckpt-000004", "latest"}, kept
    copy = tmp_path / "copy"
    copy.mkdir()
    with tarfile.open(archive) as tar:
        tar.extractall(copy)
    done = subprocess.run([BINARY, "experiment", str(grid), "--out", str(copy / "run"), "--quiet"],
                          capture_output=True, text=True)
    assert done.returncode == 0, done.stdout + done.stderr
    assert (copy / "run" / "cells" / "s" / "dhea_sup" / "seed-1" / "eval-2" / "summary.json").exists()
