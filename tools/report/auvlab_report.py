#!/usr/bin/python3
"""The report of an auvlab experiment directory (called by `auvlab report DIR`).

Reads DIR/experiment.json (written by `auvlab experiment`) and every finished cell's files, and writes
DIR/report/: the figures of the paper's evaluation (Sec. 7) as PNG and SVG, cells.csv, report.md and
report.html. Plots are matplotlib (Debian's python3-matplotlib); nothing here is drawn by hand.

  convergence   training return per episode, smoothed, mean over seeds with a 96% t-interval band (Fig. 4)
  path_length   share of successful evaluation episodes per path-length bin (Table 2)
  rates         success and collision rate against feature dimension with 95% intervals (Figs. 6-7)
  ablation      convergence of DHEA-MECD, encoder: flat and decision: single at 18 and 36 features (Fig. 8)
  trajectories  top and two side views of seabed, obstacles (their real footprints), targets and the AUV
  trajectories3d the same episode in 3-D: seabed surface, obstacles in their real shapes (Fig. 10)
  learning_curves IQM success over seeds at each training budget with its bootstrap band (cells with
                eval-<N>/ stages only)
The seed-level statistics (runs = training seeds, Agarwal et al. 2021) are seed_tables.py's sections,
computed by seed_stats.py, and the verdict on each of the paper's claims is paper_claims.py's; McNemar
over episodes (paired.py) stays, conditional on the trained networks.
The trajectory views read `auvlab view --json` (the binary in $AUVLAB_BINARY), the data the 3-D page of
`auvlab view` draws, so the shapes are the collision shapes and moving obstacles move as they did.
"""

import csv
import html
import itertools
import json
import math
import os
import shutil
import subprocess
import sys
import tempfile
import warnings

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.collections import PolyCollection  # noqa: E402
from mpl_toolkits.mplot3d.art3d import Poly3DCollection  # noqa: E402
import numpy as np  # noqa: E402

from experiment_files import EXIT_BAD_INPUT, BadInput, Experiment, drawn_episodes, exit_on_bad_input  # noqa: E402
from paired import episode_identity, paired_rows  # noqa: E402

try:
    import seed_tables  # noqa: E402
    import paper_claims  # noqa: E402
except ModuleNotFoundError as missing:  # a build or install tree whose lists of report files lack it
    paper_claims, seed_tables, SEED_TABLES_MISSING = None, None, str(missing)

# Metres: the paper's Table 2 bins, with the lengths outside them (small scenes) in the two end bins.
PATH_BINS = [(0, 200), (200, 300), (300, 350), (350, 400), (400, 500), (500, math.inf)]
PAPER_BINS = PATH_BINS[1:5]  # the four the paper's Table 2 shows
# Two-sided 96% Student-t quantiles (the paper's band) by degrees of freedom; the normal 2.054 beyond.
T96 = {1: 15.895, 2: 4.849, 3: 3.482, 4: 2.999, 5: 2.757, 6: 2.612, 7: 2.517, 8: 2.449, 9: 2.398, 10: 2.359,
       15: 2.249, 20: 2.197, 30: 2.147}


def t96(df):
    known = [k for k in T96 if k <= df]
    return T96[max(known)] if df <= 30 else 2.054


def bin_label(lo, hi):
    return f"< {hi}" if lo == 0 else f">= {lo}" if math.isinf(hi) else f"{lo}-{hi}"


def smooth(values, window):
    if len(values) == 0:
        return np.array([])
    w = max(1, min(window, len(values)))
    kernel = np.ones(w) / w
    padded = np.concatenate([np.full(w - 1, values[0]), values])
    return np.convolve(padded, kernel, mode="valid")


def wilson(successes, n, z=1.96):
    """95% Wilson score interval of a rate."""
    if n == 0:
        return (float("nan"), float("nan"))
    p = successes / n
    denom = 1 + z * z / n
    centre = (p + z * z / (2 * n)) / denom
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / denom
    return (max(0.0, centre - half), min(1.0, centre + half))


def pooled_rate(cells, key):
    """The share of the CELLS' evaluation episodes with `key` (success, collision, ...) set, pooled over
    cells: (rate, 95% Wilson low, high), or None without episodes. Where the seeds share their episodes
    (one evaluation seed for the grid), the interval is Wilson's at the number of distinct episodes: one
    episode's outcomes at several seeds are not independent, so it is the conservative (wider) bound."""
    runs = [(c, r) for c in cells for r in c["eval"]]
    if not runs:
        return None
    rate = sum(r[key] == "1" for _, r in runs) / len(runs)
    n = distinct_episodes(cells)
    lo, hi = wilson(rate * n, n)
    return (rate, lo, hi)


def distinct_episodes(cells):
    """How many different evaluation episodes the cells ran (paired.episode_identity)."""
    return len({episode_identity(c, r) for c in cells for r in c["eval"]})


def save(fig, out, name):
    fig.tight_layout()
    for ext in ("png", "svg"):
        fig.savefig(os.path.join(out, f"{name}.{ext}"), dpi=110)
    plt.close(fig)
    return f"{name}.png"


def colours(agents):
    """Distinct colours for up to 20 agents: tab10's ten, then tab20's lighter shades (an 11th agent on
    tab10 would repeat the first one's colour)."""
    tab20 = plt.get_cmap("tab20")
    order = list(range(0, 20, 2)) + list(range(1, 20, 2))
    return {a: tab20(order[i % 20]) for i, a in enumerate(agents)}


MARKERS = "osD^vP*X<>ph"


def marker(agents, agent):
    return MARKERS[agents.index(agent) % len(MARKERS)]


def line_style(agents, agent):
    """Solid for the first ten agents, dashed after: lighter colours then differ in shape too."""
    return "-" if agents.index(agent) < 10 else "--"


def convergence_axes(ax, exp, scene, agents, colour, window):
    drawn = False
    for agent in agents:
        # A cell whose training is another's (trains_with: the same learner evaluated under the supervisor)
        # would draw that training a second time, over the first.
        runs = [np.array([float(r["return"]) for r in c["train"]]) for c in exp.of(scene, agent)
                if c["train"] and not c.get("trains_with")]
        if not runs:
            continue
        n = min(len(r) for r in runs)
        curves = np.stack([smooth(r[:n], window) for r in runs])
        mean = curves.mean(axis=0)
        x = np.arange(1, n + 1)
        ax.plot(x, mean, color=colour[agent], ls=line_style(list(colour), agent), label=f"{agent} ({len(runs)} seeds)")
        if len(runs) > 1:
            half = t96(len(runs) - 1) * curves.std(axis=0, ddof=1) / math.sqrt(len(runs))
            ax.fill_between(x, mean - half, mean + half, color=colour[agent], alpha=0.2)
        drawn = True
    dim = exp.dim(scene)
    ax.set_title(f"{scene}" + (f" ({dim} features)" if dim else ""))
    ax.set_xlabel("training episode")
    ax.set_ylabel(f"return (moving average of {window})")
    ax.grid(alpha=0.3)
    if drawn:
        ax.legend(fontsize=8)
    return drawn


def learner_agents(exp):
    return [a for a in exp.agents if any(c["learner"] for c in exp.of(agent=a))]


def figure_convergence(exp, out, colour):
    learners = learner_agents(exp)
    if not learners:
        return None
    n = len(exp.scenes)
    cols = min(2, n)
    rows = math.ceil(n / cols)
    fig, axes = plt.subplots(rows, cols, figsize=(6.5 * cols, 4.2 * rows), squeeze=False)
    for i, scene in enumerate(exp.scenes):
        convergence_axes(axes[i // cols][i % cols], exp, scene, learners, colour, window=20)
    for j in range(n, rows * cols):
        axes[j // cols][j % cols].axis("off")
    fig.suptitle("Convergence: training return, mean over seeds, 96% band")
    return save(fig, out, "convergence")


def ablation_agents(exp):
    """Labels of the full DHEA-MECD and its two ablations, by their parameters; a cell evaluated under
    the supervisor is none of them, wherever the grid lists it."""
    found = {}
    for c in exp.cells:
        if c.get("agent_name") != "dhea_mecd" or c.get("supervisor"):
            continue
        p = c.get("params", {})
        kind = "flat encoder" if p.get("encoder") == "flat" else "single expert" if p.get("decision") == "single" else "full"
        found.setdefault(kind, c["agent"])
    return found


def figure_ablation(exp, out, colour):
    found = ablation_agents(exp)
    if len(found) < 2:
        return None
    wanted = [s for s in exp.scenes if exp.dim(s) in (18, 36)] or exp.scenes
    fig, axes = plt.subplots(1, len(wanted), figsize=(6.5 * len(wanted), 4.2), squeeze=False)
    for i, scene in enumerate(wanted):
        convergence_axes(axes[0][i], exp, scene, list(found.values()), colour, window=20)
    fig.suptitle("Ablation: full DHEA-MECD, encoder: flat, decision: single")
    return save(fig, out, "ablation")


def path_length_table(exp):
    rows = []
    for scene in exp.scenes:
        for agent in exp.agents:
            lengths = [float(r["path_length_m"]) for c in exp.of(scene, agent) for r in c["eval"] if r["success"] == "1"]
            shares = [sum(lo <= v < hi for v in lengths) / len(lengths) if lengths else float("nan") for lo, hi in PATH_BINS]
            rows.append({"scene": scene, "agent": agent, "successes": len(lengths), "shares": shares,
                         "median_m": float(np.median(lengths)) if lengths else float("nan")})
    return rows


def by_features(exp):
    """The grid's scenes ordered by feature count (scenes without one last), the grid's order within."""
    return sorted(exp.scenes, key=lambda s: (exp.dim(s) is None, exp.dim(s) or 0))


def share_text(value):
    return "-" if math.isnan(value) else f"{100 * value:.1f}"


def paper_length_rows(exp, table):
    """Table 2 as the paper lays it out: one row per agent; per scene, by feature count, the shares (%) of
    its successful episodes in the paper's four bins and outside them (< 200 or >= 500 m)."""
    rows = []
    for agent in exp.agents:
        row = [agent]
        for scene in by_features(exp):
            shares = next(r["shares"] for r in table if r["scene"] == scene and r["agent"] == agent)
            row += [share_text(v) for v in shares[1:5]] + [share_text(shares[0] + shares[5])]
        rows.append(row)
    header = ["agent"] + [f"{scene} ({exp.dim(scene)}): {label}" for scene in by_features(exp)
                          for label in [bin_label(lo, hi) + " m" for lo, hi in PAPER_BINS] + ["other"]]
    return header, rows


def figure_path_length(exp, out, colour, table):
    fig, axes = plt.subplots(1, len(exp.scenes), figsize=(5.5 * len(exp.scenes), 4), squeeze=False)
    width = 0.8 / max(1, len(exp.agents))
    labels = [bin_label(lo, hi) for lo, hi in PATH_BINS]
    for i, scene in enumerate(exp.scenes):
        ax = axes[0][i]
        for k, agent in enumerate(exp.agents):
            row = next(r for r in table if r["scene"] == scene and r["agent"] == agent)
            shares = [0 if math.isnan(s) else 100 * s for s in row["shares"]]
            ax.bar(np.arange(len(PATH_BINS)) + k * width, shares, width, color=colour[agent],
                   label=f"{agent} (n={row['successes']})")
        ax.set_xticks(np.arange(len(PATH_BINS)) + 0.4 - width / 2)
        ax.set_xticklabels(labels)
        ax.set_xlabel("path length of successful episodes (m)")
        ax.set_ylabel("share of successes (%)")
        ax.set_title(scene)
        ax.legend(fontsize=8)
        ax.grid(alpha=0.3, axis="y")
    return save(fig, out, "path_length")


def figure_rates(exp, out, colour):
    fig, axes = plt.subplots(1, 2, figsize=(12, 4.2))
    dims = sorted({exp.dim(s) for s in exp.scenes if exp.dim(s)})
    for rank, agent in enumerate(exp.agents):
        dodge = 0.5 * (rank - (len(exp.agents) - 1) / 2)  # side by side at each feature count
        xs, rates = [], {"success": [], "collision": []}
        for scene in exp.scenes:
            cells = [c for c in exp.of(scene, agent) if c["eval"]]
            if not cells:
                continue
            xs.append(exp.dim(scene))
            for key in rates:
                rates[key].append(pooled_rate(cells, key))
        order = np.argsort(xs)
        for ax, key in zip(axes, ("success", "collision")):
            pts = [rates[key][i] for i in order]
            x = [xs[i] + dodge for i in order]
            y = [100 * p[0] for p in pts]
            err = [[max(0.0, 100 * (p[0] - p[1])) for p in pts], [max(0.0, 100 * (p[2] - p[0])) for p in pts]]
            ax.errorbar(x, y, yerr=err, marker=marker(list(colour), agent), ls=line_style(list(colour), agent),
                        capsize=3, color=colour[agent], label=agent)
    for ax, key in zip(axes, ("success", "collision")):
        ax.set_xticks(dims)
        ax.set_xlabel("observation features")
        ax.set_ylabel(f"{key} rate (%)")
        ax.set_title(f"{key.capitalize()} rate over evaluation episodes (95% Wilson interval)")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
    return save(fig, out, "rates")


def figure_learning_curves(exp, out, colour, curves):
    """Per scene, IQM success over seeds against the training budget, one line per learner with its 95%
    stratified bootstrap band (seed_tables.learning_curves)."""
    scenes = list(curves)
    cols = min(2, len(scenes))
    rows = math.ceil(len(scenes) / cols)
    fig, axes = plt.subplots(rows, cols, figsize=(6.5 * cols, 4.2 * rows), squeeze=False)
    for i, scene in enumerate(scenes):
        ax = axes[i // cols][i % cols]
        for agent, points in curves[scene].items():
            x = [p[0] for p in points]
            ax.plot(x, [100 * p[2].value for p in points], marker=marker(list(colour), agent),
                    ls=line_style(list(colour), agent), color=colour[agent],
                    label=f"{agent} ({max(p[1] for p in points)} seeds)")
            ax.fill_between(x, [100 * p[2].low for p in points], [100 * p[2].high for p in points],
                            color=colour[agent], alpha=0.15)
        dim = exp.dim(scene)
        ax.set_title(f"{scene}" + (f" ({dim} features)" if dim else ""))
        ax.set_xticks(sorted({p[0] for points in curves[scene].values() for p in points}))
        ax.set_ylim(-3, 103)
        ax.set_xlabel("training episodes")
        ax.set_ylabel("success, IQM over seeds (%)")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
    for j in range(len(scenes), rows * cols):
        axes[j // cols][j % cols].axis("off")
    fig.suptitle("Learning curves: IQM success over seeds, 95% stratified bootstrap band")
    return save(fig, out, "learning_curves")


def episode_view(cell, episode):
    """The episode's world and motion as `auvlab view --json` gives them (the 3-D page's data): obstacles
    in their real shapes (moving ones posed per frame), the seabed, the trajectories and the events."""
    binary = os.environ.get("AUVLAB_BINARY", "auvlab")
    with tempfile.TemporaryDirectory() as tmp:
        path = os.path.join(tmp, "view.json")
        done = subprocess.run([binary, "view", os.path.join(cell["path"], "eval"), "--episode", str(episode),
                               "--json", path, "--json-only"], stdout=subprocess.DEVNULL)
        if done.returncode == EXIT_BAD_INPUT:
            raise BadInput()  # a record of the cell was refused; `auvlab view` has said which and why
        done.check_returncode()
        with open(path) as f:
            return json.load(f)


def triangles_at(mesh, pose):
    """The mesh's triangles (n x 3 x 3) in the world frame at pose [x, y, z, qw, qx, qy, qz]."""
    v = np.asarray(mesh["vertices"], float).reshape(-1, 3)
    w, x, y, z = pose[3:]
    rot = np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
                    [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
                    [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)]])
    v = v @ rot.T + np.asarray(pose[:3])
    return v[np.asarray(mesh["triangles"], int).reshape(-1, 3)]


def obstacle_poses(o, samples=5):
    """A static obstacle's one pose; a moving one's pose at `samples` frames spread over the episode."""
    poses = o["poses"]
    if len(poses) == 1:
        return [(poses[0], 0.7)]
    idx = np.linspace(0, len(poses) - 1, samples).round().astype(int)
    return [(poses[i], 0.15 + 0.55 * k / (samples - 1)) for k, i in enumerate(idx)]


def draw_footprints(ax, view, a, b):
    """Every obstacle's real footprint on the (a, b) plane: its triangles projected (rasterized, so the
    SVG stays small); moving obstacles at several frames, fading in with time, along their paths."""
    for o in view["obstacles"]:
        for pose, alpha in obstacle_poses(o):
            tris = triangles_at(o, pose)[:, :, [a, b]]
            ax.add_collection(PolyCollection(tris, facecolor="0.35", edgecolor="none", alpha=alpha, rasterized=True))
        if o["moving"]:
            path = np.asarray(o["poses"])[:, :3]
            ax.plot(path[:, a], path[:, b], ":", color="0.35", lw=1)


def seabed_grid(view, n=60):
    """The seabed's highest point per cell of an n x n grid over the workspace (NaN where it has none)."""
    seabed = view["seabed"]
    lo, hi = view["workspace"]["min"], view["workspace"]["max"]
    v = np.asarray(seabed["vertices"], float).reshape(-1, 3)
    ix = np.clip(((v[:, 0] - lo[0]) / (hi[0] - lo[0]) * n).astype(int), 0, n - 1)
    iy = np.clip(((v[:, 1] - lo[1]) / (hi[1] - lo[1]) * n).astype(int), 0, n - 1)
    z = np.full((n, n), -np.inf)
    np.maximum.at(z, (iy, ix), v[:, 2])
    z[np.isinf(z)] = np.nan
    xs = lo[0] + (np.arange(n) + 0.5) * (hi[0] - lo[0]) / n
    ys = lo[1] + (np.arange(n) + 0.5) * (hi[1] - lo[1]) / n
    return xs, ys, z


def paths(view):
    auv = np.asarray(view["frames"]["vehicle"], float)[:, :3]
    targets = np.asarray(view["frames"]["targets"], float)  # frames x targets x (x, y, z, captured)
    return auv, targets


def episode_title(cell, view):
    r = view["result"]
    return (f"{cell['scene']} / {cell['agent']} / seed {cell['seed']}, evaluation episode {view['episode']}: "
            f"{r['termination']}, {r['targets_captured']} captured, path {r['path_length_m']:.0f} m")


def mark_events(ax, view, auv, a=None, b=None):
    """Captures (green circles) and a collision or boundary exit (red cross) where the AUV was."""
    for e in view["events"]:
        p = auv[e["frame"]]
        style = {"capture": ("o", "tab:green"), "collision": ("X", "red"), "out_of_bounds": ("X", "red")}.get(e["type"])
        if not style:
            continue
        coords = (p[0], p[1], p[2]) if a is None else (p[a], p[b])
        ax.scatter(*coords, marker=style[0], s=70, facecolors="none" if style[0] == "o" else style[1],
                   edgecolors=style[1], linewidths=2, zorder=5)


def figure_trajectory(exp, out, cell, episode):
    view = episode_view(cell, episode)
    lo, hi = view["workspace"]["min"], view["workspace"]["max"]
    auv, targets = paths(view)
    fig, axes = plt.subplots(1, 3, figsize=(16, 4.8))
    views = [(0, 1, "top view", "x east (m)", "y north (m)"), (0, 2, "side view (x-z)", "x east (m)", "z up (m)"),
             (1, 2, "side view (y-z)", "y north (m)", "z up (m)")]
    grid = seabed_grid(view) if view["seabed"] else None
    for ax, (a, b, title, xl, yl) in zip(axes, views):
        if grid is not None:
            xs, ys, z = grid
            if (a, b) == (0, 1):
                tc = ax.contourf(xs, ys, z, levels=14, cmap="Blues_r", alpha=0.6)
                fig.colorbar(tc, ax=ax, label="seabed z (m)")
            else:
                with warnings.catch_warnings():  # a column the seabed's cells miss is NaN, drawn as a gap
                    warnings.simplefilter("ignore", RuntimeWarning)
                    top = np.nanmax(z, axis=0 if a == 0 else 1)
                ax.fill_between(xs if a == 0 else ys, lo[2], top, color="tan", alpha=0.6, label="seabed (highest)")
        draw_footprints(ax, view, a, b)
        for i in range(targets.shape[1]):
            ax.plot(targets[:, i, a], targets[:, i, b], "--", color="tab:red", lw=1.2)
            ax.plot(targets[-1, i, a], targets[-1, i, b], "x", color="tab:red")
        ax.plot(auv[:, a], auv[:, b], color="tab:blue", lw=1.6, label="AUV")
        ax.plot(auv[0, a], auv[0, b], "o", color="tab:blue")
        mark_events(ax, view, auv, a, b)
        ax.set_xlim(lo[a], hi[a])
        ax.set_ylim(lo[b], hi[b])
        ax.set_xlabel(xl)
        ax.set_ylabel(yl)
        ax.set_title(title)
        if (a, b) == (0, 1):
            ax.set_aspect("equal")
    axes[0].plot([], [], "--", color="tab:red", label="targets")
    axes[0].legend(fontsize=8, loc="upper left")
    fig.suptitle(episode_title(cell, view))
    name = f"trajectories_{cell['scene']}_{cell['agent']}".replace("/", "_")
    return save(fig, out, name), view


def figure_trajectory_3d(out, cell, view):
    """The episode in 3-D (the paper's Fig. 10): seabed surface, obstacles in their real shapes (moving
    ones at several frames), the targets' and the AUV's paths, captures and collisions."""
    lo, hi = view["workspace"]["min"], view["workspace"]["max"]
    auv, targets = paths(view)
    fig = plt.figure(figsize=(10, 8))
    # Drawn in order (seabed, obstacles, paths) rather than by mplot3d's depth sort, which puts paths
    # behind a transparent surface they are above.
    ax = fig.add_subplot(projection="3d", computed_zorder=False)
    if view["seabed"]:
        xs, ys, z = seabed_grid(view)
        gx, gy = np.meshgrid(xs, ys)
        ax.plot_surface(gx, gy, np.ma.masked_invalid(z), cmap="Blues_r", alpha=0.45, linewidth=0, antialiased=False,
                        rasterized=True, zorder=1)
    polys, alphas = [], []
    for o in view["obstacles"]:
        for pose, alpha in obstacle_poses(o, samples=3):
            tris = triangles_at(o, pose)
            polys.append(tris)
            alphas += [alpha] * len(tris)
    if polys:
        tris = np.concatenate(polys)
        normals = np.cross(tris[:, 1] - tris[:, 0], tris[:, 2] - tris[:, 0])
        shade = 0.35 + 0.4 * np.abs(normals[:, 2]) / (np.linalg.norm(normals, axis=1) + 1e-12)
        colours = np.column_stack([shade, shade, shade, alphas])
        ax.add_collection3d(Poly3DCollection(tris, facecolors=colours, edgecolors="none", rasterized=True, zorder=2))
    for i in range(targets.shape[1]):
        ax.plot(targets[:, i, 0], targets[:, i, 1], targets[:, i, 2], "--", color="tab:red", lw=1.2,
                label="targets" if i == 0 else None, zorder=3)
    ax.plot(auv[:, 0], auv[:, 1], auv[:, 2], color="tab:blue", lw=2, label="AUV", zorder=4)
    ax.scatter(*auv[0], color="tab:blue", s=30, zorder=4)
    mark_events(ax, view, auv)
    ax.set_xlim(lo[0], hi[0])
    ax.set_ylim(lo[1], hi[1])
    ax.set_zlim(lo[2], hi[2])
    ax.set_box_aspect((hi[0] - lo[0], hi[1] - lo[1], max(hi[2] - lo[2], 0.25 * (hi[0] - lo[0]))))
    ax.set_xlabel("x east (m)")
    ax.set_ylabel("y north (m)")
    ax.set_zlabel("z up (m)")
    ax.view_init(elev=28, azim=-60)
    ax.legend(fontsize=8, loc="upper left")
    ax.set_title(episode_title(cell, view), fontsize=10)
    name = f"trajectories3d_{cell['scene']}_{cell['agent']}".replace("/", "_")
    return save(fig, out, name)


def cell_rows(exp):
    """One row per cell. A training shared by several cells (`trains_with`) is counted once, in its
    owner's row: the others' train_env_steps and wall_time_s are their evaluation's alone."""
    rows = []
    for c in exp.cells:
        s = c["summary"] or {}
        shared = bool(c.get("trains_with"))
        t = {} if shared else c["train_summary"] or {}
        train = [] if shared else c["train"]
        rows.append({
            "scene": c["scene"], "agent": c["agent"], "seed": c["seed"], "features": s.get("observation_dim", ""),
            "done": int(c["done"]), "eval_episodes": s.get("episodes", 0),
            "success_rate": s.get("success_rate", float("nan")),
            "collision_rate": s.get("collision_rate", float("nan")),
            "out_of_bounds_rate": s.get("out_of_bounds_rate", float("nan")),
            "mean_path_length_m": s.get("mean_path_length_m", float("nan")),
            "mean_return": s.get("mean_return", float("nan")),
            "train_episodes": len(c["train"]),
            "train_env_steps": sum(int(r["steps"]) for r in train),
            "wall_time_s": float(t.get("wall_time_s", 0.0)) + float(s.get("wall_time_s", 0.0)) +
                           sum(float(st["summary"].get("wall_time_s", 0.0)) for st in c["stages"].values()),
            "trains_with": c.get("trains_with", ""),
            "train_seed": "" if c.get("train_seed") is None else c["train_seed"],
            "eval_seed": "" if c.get("eval_seed") is None else c["eval_seed"],
        })
    return rows


def rates_rows(exp):
    """Per scene and agent: the cells evaluated and their evaluation episodes pooled, with each rate's
    95% Wilson interval in percent ("r [lo, hi]")."""
    rows = []
    for scene in exp.scenes:
        for agent in exp.agents:
            cells = [c for c in exp.of(scene, agent) if c["done"] and c["eval"]]
            if not cells:
                continue
            rates = [pooled_rate(cells, key) for key in ("success", "collision", "out_of_bounds")]
            rows.append([scene, agent, len(cells), distinct_episodes(cells)] +
                        [f"{100 * r:.0f} [{100 * lo:.0f}, {100 * hi:.0f}]" for r, lo, hi in rates])
    return rows


def fmt(v):
    if isinstance(v, float):
        return "-" if math.isnan(v) else f"{v:.3g}"
    return str(v)


# The report as blocks, rendered once as Markdown and once as HTML (neither is parsed back from the
# other): ("h1" | "h2" | "p", text), ("table", header, rows), ("img", title, file).
def md_cell(text):
    return text.replace("|", "\\|")


def markdown_table(header, rows):
    lines = ["| " + " | ".join(md_cell(h) for h in header) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(md_cell(fmt(v)) for v in r) + " |" for r in rows]
    return "\n".join(lines)


def md_text(text):
    """Free text (the grid's description) as text: a line that would start a table, a heading or an
    image starts with a backslash."""
    return "\n".join("\\" + line if line[:1] in ("|", "#", "!") else line for line in text.split("\n"))


def markdown_block(block):
    kind = block[0]
    if kind == "table":
        return markdown_table(block[1], block[2])
    if kind == "img":
        return f"![{block[1]}]({block[2]})"
    return {"h1": "# ", "h2": "## ", "p": ""}[kind] + (md_text(block[1]) if kind == "p" else block[1])


def markdown(blocks):
    """Every block followed by a blank line."""
    return "\n".join(line for b in blocks for line in (markdown_block(b), "")) + "\n"


def html_table(header, rows):
    head = "<tr>" + "".join(f"<th>{html.escape(h)}</th>" for h in header) + "</tr>"
    body = ["<tr>" + "".join(f"<td>{html.escape(fmt(v))}</td>" for v in r) + "</tr>" for r in rows]
    return "\n".join(["<table>", f"<thead>{head}</thead>", "<tbody>", *body, "</tbody>", "</table>"])


def html_block(block):
    kind = block[0]
    if kind == "table":
        return html_table(block[1], block[2])
    if kind == "img":
        return f'<img src="{html.escape(block[2])}" alt="{html.escape(block[1])}">'
    return f"<{kind}>{html.escape(block[1])}</{kind}>" if block[1] else ""


HTML_STYLE = ("body { font: 14px sans-serif; margin: 16px; } p { white-space: pre-line; } img { max-width: 100%; } "
              "table { border-collapse: collapse; margin: 8px 0; } "
              "th, td { border: 1px solid #888; padding: 3px 6px; } th { background: #e8eef4; text-align: left; }")


def html_page(blocks):
    body = "\n".join(h for h in map(html_block, blocks) if h)
    return ("<!doctype html><html><head><meta charset='utf-8'><title>auvlab report</title>"
            f"<style>{HTML_STYLE}</style></head><body>\n{body}\n</body></html>\n")


def seed_statistics(exp):
    """The seed-level results every section below reads, computed once: the finished cells' runs, the
    learners' runs at every budget, the learning curves and the margins against the feature count."""
    if seed_tables is None:
        progress(f"the seed-level statistics are left out: {SEED_TABLES_MISSING} beside {__file__}")
        return {"runs": [], "stage_runs": [], "curves": {}, "dimension": {}}
    runs = seed_tables.final_runs(exp)
    stage_runs = seed_tables.stage_runs(exp)
    return {"runs": runs, "stage_runs": stage_runs, "curves": seed_tables.learning_curves(exp, stage_runs),
            "dimension": seed_tables.dimension_results(exp, runs)}


def seeds_note(runs):
    """seed_tables.seeds_note: which seeds a table rests on."""
    return seed_tables.seeds_note(runs) if seed_tables else ""


def seed_level_blocks(exp, stats):
    runs = stats["runs"]
    if seed_tables is None:
        return [("h2", "Seed-level statistics"),
                ("p", f"Not computed: {SEED_TABLES_MISSING} beside the report script (tools/report/seed_tables.py, "
                      f"seed_stats.py and paper_claims.py belong beside it, in the build and install trees alike).")]
    if not runs:
        return []
    return (seed_tables.per_seed_blocks(runs) + seed_tables.iqm_blocks(exp, runs) +
            seed_tables.improvement_blocks(exp, runs) + seed_tables.dimension_blocks(exp, runs, stats["dimension"]) +
            seed_tables.learning_blocks(stats["stage_runs"], stats["curves"]) +
            seed_tables.support_blocks(exp, runs, stats["dimension"]) + paper_claims.claims_blocks(exp, stats))


def cells_blocks(exp, rows, runs):
    return [("h2", "Cells"), ("p", seeds_note(runs)), ("table", [
        "scene", "agent", "seed", "training seed", "evaluation seed", "features", "success", "collision",
        "out of bounds", "path (m)", "return", "train episodes", "train env steps", "wall time (s)"],
        [[r["scene"], r["agent"], r["seed"], r["train_seed"] if r["train_seed"] != "" else "-",
          r["eval_seed"] if r["eval_seed"] != "" else "-", r["features"],
          r["success_rate"], r["collision_rate"], r["out_of_bounds_rate"], r["mean_path_length_m"], r["mean_return"],
          r["train_episodes"], r["train_env_steps"], r["wall_time_s"]] for r in rows])]


def length_blocks(exp, table, runs):
    """Table 2: the long table (every scene and agent, six bins) and the paper's layout (agents by the
    scenes' feature counts, its four bins)."""
    header, paper = paper_length_rows(exp, table)
    return [("h2", "Trajectory length of successful evaluation episodes (share per bin, Table 2)"),
            ("p", "Per scene and agent, the share (%) of the successful evaluation episodes, pooled over seeds, in "
                  "each bin of path length. " + seeds_note(runs)), ("table",
            ["scene", "agent", "successes"] + [bin_label(lo, hi) + " m" for lo, hi in PATH_BINS] + ["median (m)"],
            [[r["scene"], r["agent"], r["successes"]] + [s * 100 if not math.isnan(s) else float("nan") for s in r["shares"]]
             + [r["median_m"]] for r in table]), ("p", "(shares in %)"),
            ("p", "The same as the paper lays Table 2 out: one row per agent, every scene of the grid by its feature "
                  "count (in brackets), the paper's four bins and the share outside them (< 200 or >= 500 m), in %. "
                  + seeds_note(runs)),
            ("table", header, paper)]


def revisions(exp):
    """The binaries the finished cells ran, as their evaluations' summaries record them: "cells of git
    revision R" (with counts when there are several). experiment.json's revision is the last process that
    wrote it, which may have run no cell."""
    found = {}
    for c in exp.cells:
        if c["done"] and c["summary"]:
            # A cell's revisions: its evaluation's and its own training's (a shared one is its owner's).
            own = {str(c["summary"].get("git_revision", "unrecorded"))}
            if c["train_summary"] and not c.get("trains_with"):
                own.add(str(c["train_summary"].get("git_revision", "unrecorded")))
            for rev in own:
                found[rev] = found.get(rev, 0) + 1
    if not found:
        return f"git revision {exp.grid.get('git_revision', '?')} (experiment.json; no finished cell)"
    if len(found) == 1:
        return f"every finished cell of git revision {next(iter(found))}"
    listed = ", ".join(f"{rev} ({n} cells)" for rev, n in sorted(found.items(), key=lambda kv: -kv[1]))
    return f"finished cells of SEVERAL git revisions: {listed}"


def report_blocks(exp, rows, table, figures, stats):
    done = sum(c["done"] for c in exp.cells)
    runs = stats["runs"]
    blocks = [("h1", f"Report: {exp.grid['name']}"), ("p", exp.grid.get("description", "")),
              ("p", f"{done} of {len(exp.cells)} cells done; {revisions(exp)}; "
                    f"{exp.grid.get('eval_episodes', '?')} greedy evaluation episodes per cell."),
              ("h2", "Rates by scene and agent (finished cells, evaluation episodes pooled over seeds)"),
              ("p", "Episode-level: a rate pools every evaluation of the agent's finished cells; 'episodes' "
                    "counts the distinct evaluation episodes (cells of one evaluation seed share theirs), and each "
                    "95% Wilson interval is taken at that number, the conservative bound where seeds share "
                    "episodes (with the trained networks held fixed: it says nothing of another training seed); "
                    "the seed-level statistics below count seeds. " + seeds_note(runs)),
              ("table", ["scene", "agent", "cells", "episodes", "success % [95% Wilson]",
                         "collision % [95% Wilson]", "out of bounds % [95% Wilson]"], rates_rows(exp))]
    blocks += seed_level_blocks(exp, stats)
    blocks += paired_blocks(exp, runs)
    blocks += cells_blocks(exp, rows, runs)
    blocks += length_blocks(exp, table, runs)
    for title, fig in figures:
        blocks += [("h2", title), ("img", title, fig)]
    return blocks


def paired_blocks(exp, runs):
    reference = ablation_agents(exp).get("full")
    paired = paired_rows(exp, reference) if reference else []
    if not paired:
        return []
    used = [r for r in runs if r["agent"] in {row[1] for row in paired} | {reference}]
    return [("h2", f"{reference} against each agent, on the same evaluation episodes "
                   f"(conditional on the trained networks)"),
            ("p", f"Per scene: the evaluation episodes both ran (the same evaluation seed and episode: the same "
                  f"start, targets and world); on how many of them {reference} succeeded (collided) more often "
                  f"than the other agent and on how many less (an episode run at several training seeds, as where "
                  f"the seeds share one evaluation seed, counts once, by its seeds' share); p: a two-sided sign "
                  f"test on those episodes (McNemar's exact test where every seed has episodes of its own); Holm: p adjusted "
                  f"over the scene's comparisons on that metric (read a difference as shown where it is below 0.05). "
                  f"Conditional on the trained networks: the test holds each agent's trained networks fixed and "
                  f"takes only the evaluation episodes as random, so it says whether these networks differ on these "
                  f"episodes, and nothing about another training seed (for that, the seed-level statistics above). "
                  + seeds_note(used)),
            ("table", ["scene", "agent", "episodes", f"success: {reference} more / less often", "p",
                       "Holm", f"collision: {reference} more / less often", "p", "Holm"], paired)]


def progress(message):
    """A progress line on stderr (stdout keeps the report's one-line result)."""
    print(f"report: {message}", file=sys.stderr, flush=True)


def cells_read(done, total):
    """About ten progress lines however many cells the grid has, the last at total/total."""
    if done == total or done % max(1, total // 10) == 0:
        progress(f"read {done}/{total} cells")


def main():
    """Writes ROOT/report/ whole or not at all: into a new folder beside it, swapped in when done, so a
    refused input or a stop midway leaves the previous report as it was."""
    if len(sys.argv) != 2 or sys.argv[1].startswith("-"):
        print("usage: auvlab_report.py DIR  (the experiment directory; `auvlab report DIR` runs this)",
              file=sys.stderr)
        sys.exit(0 if sys.argv[1:] in (["-h"], ["--help"]) else EXIT_BAD_INPUT)
    root = sys.argv[1]
    final = os.path.join(root, "report")
    out = None
    try:
        out = tempfile.mkdtemp(prefix=".report-new-", dir=root)
        os.chmod(out, 0o755)
        figures = write_report(root, out)
    except OSError as e:  # a full disk, a folder that cannot be written: bad input, not a traceback
        if out:
            shutil.rmtree(out, ignore_errors=True)
        raise BadInput(f"{e.filename or root}: cannot write the report: {e.strerror or e}; "
                       "the previous report is unchanged") from None
    except BaseException:
        if out:
            shutil.rmtree(out, ignore_errors=True)
        raise
    old = None
    if os.path.isdir(final):
        old = tempfile.mkdtemp(prefix=".report-old-", dir=root)
        os.rename(final, os.path.join(old, "report"))
    os.rename(out, final)
    if old:
        shutil.rmtree(old)
    print(f"wrote {final}/report.md, report.html, cells.csv and {figures} figures")


def draw_figures(exp, out, colour, table, curves):
    """Every figure as (title, PNG file name), each announced on stderr before it is drawn."""
    drawn = list(drawn_episodes(exp))
    convergence, ablation = bool(learner_agents(exp)), len(ablation_agents(exp)) >= 2
    steps, total = itertools.count(1), convergence + ablation + bool(curves) + 2 + 2 * len(drawn)

    def announce(name):
        progress(f"drawing figure {next(steps)}/{total}: {name}")

    figures = []
    if convergence:
        announce("convergence")
        figures.append(("Convergence (Fig. 4)", figure_convergence(exp, out, colour)))
    if ablation:
        announce("ablation")
        figures.append(("Ablation (Fig. 8)", figure_ablation(exp, out, colour)))
    if curves:
        announce("learning_curves")
        figures.append(("Learning curves (IQM success over seeds)", figure_learning_curves(exp, out, colour, curves)))
    announce("path_length")
    figures.append(("Trajectory length distribution (Table 2)", figure_path_length(exp, out, colour, table)))
    announce("rates")
    figures.append(("Success and collision rate against feature dimension (Figs. 6-7)", figure_rates(exp, out, colour)))
    for scene, agent, c, ep, _ in drawn:
        announce(f"trajectories_{scene}_{agent}")
        fig, view = figure_trajectory(exp, out, c, ep)
        figures.append((f"Trajectories: {scene}, {agent} (Fig. 10)", fig))
        announce(f"trajectories3d_{scene}_{agent}")
        figures.append((f"Trajectories in 3-D: {scene}, {agent} (Fig. 10)", figure_trajectory_3d(out, c, view)))
    return figures


def write_report(root, out):
    exp = Experiment(root, progress=cells_read)
    colour = colours(exp.agents)
    table = path_length_table(exp)
    progress("computing the seed-level statistics")
    stats = seed_statistics(exp)
    figures = draw_figures(exp, out, colour, table, stats["curves"])

    rows = cell_rows(exp)
    keys = list(rows[0].keys()) if rows else []
    with open(os.path.join(out, "cells.csv"), "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=keys)
        w.writeheader()
        w.writerows(rows)

    progress("writing report.md and report.html")
    blocks = report_blocks(exp, rows, table, figures, stats)
    with open(os.path.join(out, "report.md"), "w") as f:
        f.write(markdown(blocks))
    with open(os.path.join(out, "report.html"), "w") as f:
        f.write(html_page(blocks))
    return len(figures)


if __name__ == "__main__":
    exit_on_bad_input(main)
