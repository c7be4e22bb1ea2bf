"""An auvlab experiment directory's files as the report reads them: DIR/experiment.json and every
cell's records, and which evaluation episode the report draws per scene and agent. Without plotting, so
that scripts/pack-experiment.py reads the same choice without matplotlib.

Every record is checked as it is read: a file that is not what auvlab writes raises BadInput naming the
file (and the line and field), which the scripts turn into auvlab's exit 2 for a refused input."""
import csv
import json
import math
import os
import re
import sys

EXIT_BAD_INPUT = 2  # auvlab's exit code for a refused input (common/error.h)

# What the report reads of the records: the grid's keys per cell, and the numeric columns of a cell's
# train/ and eval/ episodes.csv.
CELL_KEYS = ("id", "dir", "scene", "agent", "seed", "learner")
EPISODE_COLUMNS = ("episode", "return", "steps", "success", "path_length_m")
SUMMARY_NUMBERS = ("observation_dim", "episodes", "success_rate", "collision_rate", "out_of_bounds_rate",
                   "mean_path_length_m", "mean_return", "wall_time_s")
# A cell's evaluations at intermediate training budgets: eval-<N>/ beside eval/ (issue 38 item 2), N
# training episodes; eval/ is the cell's final budget.
STAGE = re.compile(r"eval-([0-9]+)")
# The run seeds of tuning and probing (core/app/include/auvlab/app/seed_roles.h): results must not rest on them.
TUNING_SEEDS = (900000, 999999)
# Parts of a resolved scene that are not its world: two scenes that differ only in these are one world.
NOT_THE_WORLD = ("name", "description", "observation", "agent", "supervisor")


class BadInput(Exception):
    """A record was refused. The message names the file, line and field; an empty one means that the
    refusal is already on stderr (`auvlab view` printed it)."""


def exit_on_bad_input(main):
    """Runs main(); a refused record is its message on stderr and exit 2."""
    try:
        main()
    except BadInput as e:
        if str(e):
            print(f"error: {e}", file=sys.stderr)
        sys.exit(EXIT_BAD_INPUT)


def read_json(path):
    """The JSON object in PATH."""
    try:
        with open(path) as f:
            value = json.load(f)
    except json.JSONDecodeError as e:
        raise BadInput(f"{path}:{e.lineno}:{e.colno}: not JSON: {e.msg}") from None
    except (OSError, UnicodeDecodeError) as e:
        raise BadInput(f"{path}: cannot be read: {getattr(e, 'strerror', None) or e}") from None
    if not isinstance(value, dict):
        raise BadInput(f"{path}:1:1: not a JSON object")
    return value


def read_summary(path):
    """A summary.json (None if absent) whose fields that the report reads are numbers."""
    if not os.path.exists(path):
        return None
    summary = read_json(path)
    for key in SUMMARY_NUMBERS:
        value = summary.get(key, 0)
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise BadInput(f"{path}: {key}: {json.dumps(value)} is not a number")
    return summary


def read_csv(path, numeric=()):
    """The rows of PATH as dicts (none if it is absent); every row must have all the header's fields and
    the NUMERIC columns numbers."""
    if not os.path.exists(path):
        return []
    try:
        with open(path, newline="") as f:
            reader = csv.DictReader(f)
            missing = [c for c in numeric if c not in (reader.fieldnames or [])]
            if missing:
                raise BadInput(f"{path}:1: no column '{missing[0]}'")
            rows = []
            for row in reader:
                check_row(path, reader.line_num, row, numeric)
                rows.append(row)
            return rows
    except (OSError, UnicodeDecodeError, csv.Error) as e:
        raise BadInput(f"{path}: cannot be read: {getattr(e, 'strerror', None) or e}") from None


def check_row(path, line, row, numeric):
    if None in row or None in row.values():
        raise BadInput(f"{path}:{line}: the row has another number of fields than the header")
    for column in numeric:
        try:
            math.isnan(float(row[column]))
        except ValueError:
            raise BadInput(f"{path}:{line}: {column}: '{row[column]}' is not a number") from None


def config_blocks(path):
    """A config.yaml that auvlab wrote, as its top-level blocks: {key: [(line number, line), ...]}, the
    indented lines under each `key:`. auvlab writes block style with two spaces per level, so this needs
    no YAML library (python3-yaml is not a dependency). {} if the file is absent."""
    if not os.path.exists(path):
        return {}
    blocks, current = {}, None
    try:
        with open(path) as f:
            for number, line in enumerate(f, 1):
                line = line.rstrip("\n")
                if line[:1] not in ("", " ", "#"):
                    current = blocks.setdefault(line[:-1], []) if line.endswith(":") else None
                elif current is not None and line.strip():
                    current.append((number, line))
    except (OSError, UnicodeDecodeError) as e:
        raise BadInput(f"{path}: cannot be read: {getattr(e, 'strerror', None) or e}") from None
    return blocks


def config_seed(path, block):
    """The run seed in a config.yaml's BLOCK (`run` of an evaluation, `train` of a training): its
    `seed:` line; None if the file or the line is absent."""
    for number, line in config_blocks(path).get(block, []):
        if line.startswith("  seed:"):
            value = line.split(":", 1)[1].strip()
            if not value.isdigit():
                raise BadInput(f"{path}:{number}: {block}.seed: '{value}' is not a seed")
            return int(value)
    return None


def world_of(path):
    """The resolved scene of a config.yaml without its parts in NOT_THE_WORLD (the observation preset,
    the agent, ...), as one text, a file named by an absolute path by its file name alone (meshes resolve
    to the checkout that ran the cell); None if the file is absent. Equal texts: the same world."""
    parts, key = {}, None
    for _, line in config_blocks(path).get("scene", []):
        if line[2:3] != " ":
            key = line[2:].split(":", 1)[0]
        parts.setdefault(key, []).append(re.sub(r": /\S*/", ": ", line))
    if not parts:
        return None
    return "\n".join(line for k, lines in parts.items() if k not in NOT_THE_WORLD for line in lines)


def read_stages(cell_dir):
    """The cell's finished evaluations at intermediate budgets: {N: {"eval": rows, "summary": summary,
    "eval_seed": seed}} for every eval-<N>/ with a summary.json."""
    names = sorted(os.listdir(cell_dir)) if os.path.isdir(cell_dir) else []
    stages = {}
    for name in names:
        d = os.path.join(cell_dir, name)
        if not STAGE.fullmatch(name) or not os.path.isdir(d):
            continue
        summary = read_summary(os.path.join(d, "summary.json"))
        if summary is not None:
            stages[int(STAGE.fullmatch(name).group(1))] = {
                "eval": read_csv(os.path.join(d, "episodes.csv"), EPISODE_COLUMNS), "summary": summary,
                "eval_seed": config_seed(os.path.join(d, "config.yaml"), "run")}
    return stages


class Experiment:
    def __init__(self, root, progress=None):
        """PROGRESS, when given, is called as progress(cells read, cells) after every cell."""
        self.root = root
        grid_file = os.path.join(root, "experiment.json")
        self.grid = read_json(grid_file)
        listed = grid_cells(grid_file, self.grid)
        self.cells = []
        for i, c in enumerate(listed):
            self.cells.append(self.read_cell(grid_file, i, c))
            if progress:
                progress(i + 1, len(listed))
        self.scenes = list(dict.fromkeys(c["scene"] for c in self.cells))
        self.agents = list(dict.fromkeys(c["agent"] for c in self.cells))

    def read_cell(self, grid_file, index, c):
        missing = [k for k in CELL_KEYS if k not in c]
        if missing:
            raise BadInput(f"{grid_file}: cells[{index}]: no '{missing[0]}'")
        d = os.path.join(self.root, str(c["dir"]))
        cell = dict(c)
        cell["path"] = d
        cell["done"] = os.path.exists(os.path.join(d, "cell.json"))
        cell["train"] = read_csv(os.path.join(d, "train", "episodes.csv"), EPISODE_COLUMNS)
        cell["summary"] = read_summary(os.path.join(d, "eval", "summary.json"))
        # An evaluation counts once its summary is written: the rows of one still running (or cut off by a
        # time limit) are not a result.
        cell["eval"] = read_csv(os.path.join(d, "eval", "episodes.csv"), EPISODE_COLUMNS) if cell["summary"] else []
        cell["train_summary"] = read_summary(os.path.join(d, "train", "summary.json"))
        cell["eval_seed"] = config_seed(os.path.join(d, "eval", "config.yaml"), "run")
        cell["train_seed"] = config_seed(os.path.join(d, "train", "config.yaml"), "train") if c["learner"] else None
        if cell["train_seed"] is None and c["learner"]:
            cell["train_seed"] = c["seed"]  # as cell.json and experiment.json name it
        cell["stages"] = read_stages(d)
        return cell

    def world(self, scene):
        """The world of the scene (world_of its first evaluated cell's eval/config.yaml), or None."""
        for c in self.of(scene):
            if c["summary"]:
                return world_of(os.path.join(c["path"], "eval", "config.yaml"))
        return None

    def dim(self, scene):
        for c in self.cells:
            if c["scene"] == scene and c["summary"] and "observation_dim" in c["summary"]:
                return int(c["summary"]["observation_dim"])
        return None

    def of(self, scene=None, agent=None):
        return [c for c in self.cells if (scene is None or c["scene"] == scene) and (agent is None or c["agent"] == agent)]


def grid_cells(grid_file, grid):
    cells = grid.get("cells")
    if not isinstance(cells, list) or not all(isinstance(c, dict) for c in cells):
        raise BadInput(f"{grid_file}: cells: not a list of cells")
    return cells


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
