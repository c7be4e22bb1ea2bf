"""An auvlab experiment directory's files as the report reads them: DIR/experiment.json and every
cell's records, and which evaluation episode the report draws per scene and agent. Without plotting, so
that scripts/pack-experiment.py reads the same choice without matplotlib."""
import csv
import json
import os


def read_csv(path):
    if not os.path.exists(path):
        return []
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


class Experiment:
    def __init__(self, root):
        self.root = root
        with open(os.path.join(root, "experiment.json")) as f:
            self.grid = json.load(f)
        self.cells = []
        for c in self.grid["cells"]:
            d = os.path.join(root, c["dir"])
            cell = dict(c)
            cell["path"] = d
            cell["done"] = os.path.exists(os.path.join(d, "cell.json"))
            cell["train"] = read_csv(os.path.join(d, "train", "episodes.csv"))
            cell["eval"] = read_csv(os.path.join(d, "eval", "episodes.csv"))
            summary = os.path.join(d, "eval", "summary.json")
            cell["summary"] = json.load(open(summary)) if os.path.exists(summary) else None
            train_summary = os.path.join(d, "train", "summary.json")
            cell["train_summary"] = json.load(open(train_summary)) if os.path.exists(train_summary) else None
            self.cells.append(cell)
        self.scenes = list(dict.fromkeys(c["scene"] for c in self.cells))
        self.agents = list(dict.fromkeys(c["agent"] for c in self.cells))

    def dim(self, scene):
        for c in self.cells:
            if c["scene"] == scene and c["summary"]:
                return int(c["summary"]["observation_dim"])
        return None

    def of(self, scene=None, agent=None):
        return [c for c in self.cells if (scene is None or c["scene"] == scene) and (agent is None or c["agent"] == agent)]


def drawn_episodes(exp):
    """The evaluation episode drawn per scene and agent: of the first evaluated cell in the grid's order,
    its first successful episode, or its first. Yields (scene, agent, cell, episode, trajectory file),
    skipping cells evaluated without trajectories. The figures and scripts/pack-experiment.py (which
    keeps only these trajectories) both ask here."""
    for scene in exp.scenes:
        for agent in exp.agents:
            cells = [c for c in exp.of(scene, agent) if c["eval"]]
            if not cells:
                continue
            c = cells[0]
            ep = next((i for i, r in enumerate(c["eval"]) if r["success"] == "1"), 0)
            path = os.path.join(c["path"], "eval", "trajectories", f"episode_{ep:05d}.csv")
            if os.path.exists(path):
                yield scene, agent, c, ep, path
