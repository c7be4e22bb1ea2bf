"""auvlab.Env with render_mode "human" (issue 43 item 1): render() writes `auvlab view`'s self-contained 3-D
replay page of the episode so far, built from the env's scene, the episode's seed and the frames the C++
reset and step record (one after reset, one after each step), to the file the caller named. Run by ctest
(Python.Pytest) with AUVLAB_BINARY naming the built `auvlab`."""
import json
import os
import pickle
import shutil
import subprocess
import tempfile

import pytest

import auvlab

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__)))))
BINARY = os.environ.get("AUVLAB_BINARY", os.path.join(ROOT, "build", "bin", "auvlab"))
DENSE = os.path.join(ROOT, "scenes", "tracking_dense.yaml")  # drifting and patrolling obstacles, a current
DATA_OPEN = '<script type="application/json" id="episode-data">'


def page_data(path):
    """The JSON embedded in a replay page (the element's text, as the page's script reads it)."""
    with open(path, encoding="utf-8") as f:
        page = f.read()
    begin = page.index(DATA_OPEN) + len(DATA_OPEN)
    return json.loads(page[begin:page.index("</script>", begin)])


def steps(env, n):
    for _ in range(n):
        _, _, terminated, truncated, _ = env.step((0, [1.0, 0.0, 0.0, 0.0]))
        assert not (terminated or truncated)


def test_human_is_a_declared_render_mode():
    assert auvlab.Env.metadata["render_modes"] == ["rgb_array", "human"]
    assert auvlab.Env(DENSE, render_mode="human").render_mode == "human"


def test_render_writes_the_page_of_the_episode_so_far_a_frame_after_reset_and_after_each_step(tmp_path):
    page = tmp_path / "replay.html"
    env = auvlab.Env(DENSE, render_mode="human", render_path=page)
    assert env.render_path == str(page)
    env.reset(seed=5)
    assert env.render() is None  # Gymnasium's "human" mode returns nothing
    data = page_data(page)
    assert data["format"] == "auvlab-episode-view/1" and data["seed"] == "5"
    assert len(data["frames"]["time_s"]) == 1 and data["result"]["steps"] == 0

    steps(env, 12)
    env.render()
    data = page_data(page)
    frames = data["frames"]
    assert [len(frames[k]) for k in ("time_s", "vehicle", "targets", "clearance_m")] == [13] * 4
    assert data["result"]["steps"] == 12 and data["events"][-1] == {"frame": 12, "type": "running"}
    state = env._scene_state()
    assert frames["time_s"][-1] == pytest.approx(state["time_s"])
    assert frames["vehicle"][-1][:3] == pytest.approx(list(state["vehicle"]), abs=0.006)  # centimetres
    assert frames["vehicle"][0][:3] != frames["vehicle"][-1][:3]
    moving = [o for o in data["obstacles"] if o["moving"]]
    assert moving and all(len(o["poses"]) == 13 for o in moving)
    with open(page, encoding="utf-8") as f:
        assert "THREE" in f.read()  # three.js inlined: the page opens offline

    env.reset(seed=6)
    env.render()
    data = page_data(page)
    assert len(data["frames"]["time_s"]) == 1 and data["seed"] == "6" and data["episode"] == 1


def test_the_page_of_a_run_episode_replayed_in_python_holds_auvlab_views_frames_after_its_reset_frame(tmp_path):
    run = tmp_path / "run"
    subprocess.run([BINARY, "run", DENSE, "--agent", "greedy", "--episodes", "2", "--seed", "3", "--out", str(run),
                    "--quiet"], check=True, capture_output=True)
    subprocess.run([BINARY, "view", str(run), "--episode", "1", "--json", str(tmp_path / "view.json"),
                    "--json-only"], check=True, capture_output=True)
    with open(tmp_path / "view.json") as f:
        view = json.load(f)

    env = auvlab.Env(DENSE, render_mode="human", render_path=tmp_path / "python.html")
    auvlab.run_episode(env, auvlab.Agent("greedy", env), 3, 1)
    env.render()
    data = page_data(tmp_path / "python.html")

    for key in ("format", "scene", "seed", "workspace", "hull", "capture_radius_m", "seabed", "current"):
        assert data[key] == view[key], key
    n = len(view["frames"]["time_s"])  # `auvlab view`: one frame per step (a trajectory row)
    assert n == view["result"]["steps"] == data["result"]["steps"] and len(data["frames"]["time_s"]) == n + 1
    mine, theirs = data["frames"], view["frames"]
    assert mine["time_s"][1:] == pytest.approx(theirs["time_s"], abs=1e-3)   # the file's 3 decimals
    assert mine["clearance_m"][1:] == pytest.approx(theirs["clearance_m"], abs=1e-4)
    for k in range(n):
        # the file holds 4 decimals, rounded to centimetres here: a value at a half centimetre may differ by 1
        assert mine["vehicle"][k + 1][:3] == pytest.approx(theirs["vehicle"][k][:3], abs=0.0101)
        assert mine["vehicle"][k + 1][3:] == pytest.approx(theirs["vehicle"][k][3:], abs=1e-5)
        for a, b in zip(mine["targets"][k + 1], theirs["targets"][k]):
            assert a[:3] == pytest.approx(b[:3], abs=0.0101) and a[3] == b[3]
    assert [{**e, "frame": e["frame"] - 1} for e in data["events"]] == view["events"]
    for a, b in zip(data["obstacles"], view["obstacles"]):
        assert (a["name"], a["vertices"], a["triangles"]) == (b["name"], b["vertices"], b["triangles"])
        assert a["poses"][-len(b["poses"]):] == b["poses"]  # at the same times
    for key in ("termination", "success", "targets_captured", "steps"):
        assert data["result"][key] == view["result"][key], key
    assert data["result"]["return"] == pytest.approx(view["result"]["return"], abs=1e-6)


def test_without_a_render_path_the_page_goes_to_a_new_temporary_folder(tmp_path, monkeypatch):
    monkeypatch.setattr(tempfile, "tempdir", str(tmp_path))
    env = auvlab.Env(DENSE, {"episode.max_steps": 5}, render_mode="human")
    assert env.render_path is None
    env.reset(seed=1)
    env.render()
    folder, name = os.path.split(env.render_path)
    assert name == "episode.html" and os.path.dirname(folder) == str(tmp_path)
    assert os.path.basename(folder).startswith("auvlab-view-") and page_data(env.render_path)["seed"] == "1"
    env.render()
    assert os.listdir(tmp_path) == [os.path.basename(folder)]  # one folder per env, the page replaced


def test_a_render_path_that_cannot_be_written_is_a_value_error_naming_it(tmp_path):
    with pytest.raises(ValueError, match=r"render_path = .*no directory .*missing"):
        auvlab.Env(DENSE, render_mode="human", render_path=tmp_path / "missing" / "page.html")
    with pytest.raises(ValueError, match=r"render_path = .* is a directory"):
        auvlab.Env(DENSE, render_mode="human", render_path=tmp_path)
    with pytest.raises(ValueError, match=r"render_path = .*render_mode is 'rgb_array'"):
        auvlab.Env(DENSE, render_mode="rgb_array", render_path=tmp_path / "page.html")
    folder = tmp_path / "gone"
    folder.mkdir()
    env = auvlab.Env(DENSE, render_mode="human", render_path=folder / "page.html")
    with pytest.raises(ValueError, match=r"reset\(\) first"):
        env.render()
    env.reset(seed=1)
    shutil.rmtree(folder)  # removed under the env: the write fails, naming the file
    with pytest.raises(auvlab.ConfigError, match="page.html"):
        env.render()


def test_render_path_survives_pickling(tmp_path):
    env = auvlab.Env(DENSE, render_mode="human", render_path=tmp_path / "page.html")
    copy = pickle.loads(pickle.dumps(env))
    assert copy.render_mode == "human" and copy.render_path == str(tmp_path / "page.html")
    copy.reset(seed=2)
    copy.render()
    assert page_data(tmp_path / "page.html")["seed"] == "2"
