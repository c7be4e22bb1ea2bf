#!/usr/bin/env python3
"""Give an experiment file's learners the values their tuning studies found best.

    scripts/apply-tuned.py EXPERIMENT STUDIES_DIR [--check]

For every agent entry of EXPERIMENT (a one-line flow mapping under `agents:`, as the shipped files
write them) whose `name` has a finished study STUDIES_DIR/<name>/ (study.json counts every trial), the
entry's params become the study's best.yaml params with the entry's own params on top: an ablation
(`{label: dhea_single, name: dhea_mecd, params: {decision: single}}`) keeps its switch and takes the
rest from its learner's study, so it differs from the tuned learner in the switch only
(docs/tuning.md). Entries without a study (classical agents, the paper configuration) are left as
written; so are comments and every other line. Prints one line per entry; an entry whose study is
missing or unfinished is named and left alone.

--check: write nothing; exit 1 when the file would change (the grid's entries must be the studies').
"""
import json
import sys
from pathlib import Path

import yaml


def finished_best(study: Path):
    """The best.yaml params of a finished study, with its trial and objective; None when not finished."""
    status = study / "study.json"
    best = study / "best.yaml"
    if not status.is_file() or not best.is_file():
        return None
    s = json.loads(status.read_text())
    if s.get("counts", {}).get("counted", 0) < s["trials"]:
        return None
    entries = yaml.safe_load(best.read_text())
    header = best.read_text().splitlines()[0]
    return entries[0].get("params", {}), header


def flow(value) -> str:
    """One line of YAML flow style, keys in the order given."""
    if isinstance(value, dict):
        return "{" + ", ".join(f"{k}: {flow(v)}" for k, v in value.items()) + "}"
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float):
        return repr(value)
    return str(value)


def rewrite(line: str, studies: Path, log):
    stripped = line.lstrip()
    if not stripped.startswith("- {"):
        return line
    entry = yaml.safe_load(stripped[2:])
    if not isinstance(entry, dict) or entry.get("name") is None:
        return line
    name = entry["name"]
    label = entry.get("label", name)
    found = finished_best(studies / name) if (studies / name).is_dir() else None
    if found is None:
        log(f"{label}: no finished study of {name}; left as written")
        return line
    tuned, header = found
    own = entry.get("params", {}) or {}
    switches = {k: v for k, v in own.items() if k not in tuned}
    entry["params"] = {**tuned, **switches}
    ordered = {k: entry[k] for k in ("label", "name") if k in entry}
    ordered.update({k: v for k, v in entry.items() if k not in ordered and k != "params"})
    ordered["params"] = entry["params"]
    log(f"{label}: {name}'s study ({header.split('best of ')[-1]})"
        + (f" + {flow(switches)}" if switches else ""))
    return line[: len(line) - len(stripped)] + "- " + flow(ordered) + "\n"


def main() -> int:
    args = [a for a in sys.argv[1:] if a != "--check"]
    if len(args) != 2:
        print(__doc__.strip(), file=sys.stderr)
        return 2
    path, studies = Path(args[0]), Path(args[1])
    if not path.is_file() or not studies.is_dir():
        print(f"apply-tuned: {path if not path.is_file() else studies}: not found", file=sys.stderr)
        return 2
    text = path.read_text()
    lines, in_agents = [], False
    for line in text.splitlines(keepends=True):
        if not line.startswith((" ", "-", "#")):
            in_agents = line.startswith("agents:")
        lines.append(rewrite(line, studies, lambda m: print(f"apply-tuned: {m}"))
                     if in_agents else line)
    new = "".join(lines)
    if "--check" in sys.argv:
        return 0 if new == text else 1
    if new != text:
        tmp = path.with_suffix(path.suffix + ".tmp")
        tmp.write_text(new)
        tmp.replace(path)
    return 0


if __name__ == "__main__":
    sys.exit(main())
