"""The Python examples (examples/python/) run as their docstrings say and check what they claim (the
spawned workers' episodes equal the serial ones). Run by ctest (Python.Pytest)."""
import os
import subprocess
import sys

import auvlab

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__)))))


def test_the_gym_style_example_runs_its_episodes_writes_a_png_and_agrees_with_its_spawned_workers(tmp_path):
    png = tmp_path / "last.png"
    done = subprocess.run([sys.executable, os.path.join(ROOT, "examples", "python", "gym_style.py"),
                           "--episodes", "2", "--max-steps", "40", "--workers", "2", "--png", str(png)],
                          capture_output=True, text=True, timeout=300, cwd=tmp_path,
                          env=dict(os.environ, PYTHONPATH=os.path.dirname(os.path.dirname(auvlab.__file__))))
    assert done.returncode == 0, done.stderr
    assert "episode 1:" in done.stdout and "the same 2 episodes" in done.stdout
    assert png.read_bytes().startswith(b"\x89PNG\r\n\x1a\n")


def test_the_vector_speed_example_measures_the_four_ways(tmp_path):
    done = subprocess.run([sys.executable, os.path.join(ROOT, "examples", "python", "vector_speed.py"),
                           "--envs", "4", "--seconds", "0.2", "--workers", "2"],
                          capture_output=True, text=True, timeout=300, cwd=tmp_path,
                          env=dict(os.environ, PYTHONPATH=os.path.dirname(os.path.dirname(auvlab.__file__))))
    assert done.returncode == 0, done.stderr
    assert "4 envs: python loop" in done.stdout and "2 processes" in done.stdout, done.stdout


def test_the_cleanrl_style_dqn_trains_on_the_vector_env_ends_episodes_and_reports_sps(tmp_path):
    done = subprocess.run([sys.executable, os.path.join(ROOT, "examples", "python", "cleanrl_dqn.py"),
                           "--num-envs", "4", "--threads", "2", "--total-steps", "2400", "--max-steps", "50",
                           "--learning-starts", "200"],
                          capture_output=True, text=True, timeout=300, cwd=tmp_path,
                          env=dict(os.environ, PYTHONPATH=os.path.dirname(os.path.dirname(auvlab.__file__))))
    assert done.returncode == 0, done.stderr
    ends = [line for line in done.stdout.splitlines() if line.startswith("global_step=")]
    assert len(ends) >= 4 * (2400 // 4 // 51) - 4, done.stdout  # every env ended its 50-step episodes
    assert "SPS: " in done.stdout and f"{len(ends)} episodes" in done.stdout, done.stdout


def test_the_wrapper_speed_example_measures_raw_and_both_wrappers(tmp_path):
    done = subprocess.run([sys.executable, os.path.join(ROOT, "examples", "python", "wrapper_speed.py"),
                           "--envs", "2", "--seconds", "0.2"],
                          capture_output=True, text=True, timeout=300, cwd=tmp_path,
                          env=dict(os.environ, PYTHONPATH=os.path.dirname(os.path.dirname(auvlab.__file__))))
    assert done.returncode == 0, done.stderr
    assert "2 envs, 2 threads: raw " in done.stdout and "FlatActions" in done.stdout, done.stdout
