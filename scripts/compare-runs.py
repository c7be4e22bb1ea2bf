#!/usr/bin/env python3
"""Compare two run or experiment directories of the same seeded command, made by two binaries.

    scripts/compare-runs.py OLD_DIR NEW_DIR

Every CSV file (episodes.csv, trajectories, the report's cells.csv) and every summary.json under OLD_DIR
must have its counterpart under NEW_DIR with the same content, apart from what measures time or names
the binary: the summaries' and cells.csv's rates, wall times and revisions. Checkpoints, logs and locks
are not compared (a checkpoint holds the binary's revision; the episodes it led to are). Prints one line
per file that differs or is missing and a count; exit 1 when anything differs.
"""
import csv
import json
import sys
from pathlib import Path

# Keys and columns that measure the machine or name the binary, not the seeded computation: rates
# (*_per_second), times (*_time_s, wall_s) and revisions.
OTHER_MACHINE_KEYS = {"git_revision", "revision", "wall_s"}


def is_timing(key: str) -> bool:
    return key in OTHER_MACHINE_KEYS or key.endswith("_per_second") or key.endswith("_time_s")


def strip_json(value):
    if isinstance(value, dict):
        return {k: strip_json(v) for k, v in value.items() if not is_timing(k)}
    if isinstance(value, list):
        return [strip_json(v) for v in value]
    return value


def read_csv(path: Path):
    with path.open(newline="") as f:
        rows = list(csv.reader(f))
    if not rows:
        return rows
    keep = [i for i, name in enumerate(rows[0]) if not is_timing(name)]
    return [[row[i] for i in keep if i < len(row)] for row in rows]


def compared(root: Path):
    for path in sorted(root.rglob("*")):
        if not path.is_file() or "checkpoints" in path.parts:
            continue
        if path.suffix == ".csv" or path.name == "summary.json":
            yield path.relative_to(root)


def same(old: Path, new: Path) -> bool:
    if old.suffix == ".csv":
        if old.name == "cells.csv":
            return read_csv(old) == read_csv(new)
        return old.read_bytes() == new.read_bytes()
    return strip_json(json.loads(old.read_text())) == strip_json(json.loads(new.read_text()))


def main() -> int:
    if len(sys.argv) != 3:
        print(__doc__.strip(), file=sys.stderr)
        return 2
    old_root, new_root = Path(sys.argv[1]), Path(sys.argv[2])
    for root in (old_root, new_root):
        if not root.is_dir():
            print(f"compare-runs: {root}: not a directory", file=sys.stderr)
            return 2
    files = list(compared(old_root))
    extra = sorted(set(compared(new_root)) - set(files))
    differ = [f for f in files if not (new_root / f).is_file() or not same(old_root / f, new_root / f)]
    for f in differ:
        print(f"DIFFERENT  {new_root.name}/{f}" if (new_root / f).is_file() else f"MISSING    {new_root.name}/{f}")
    for f in extra:
        print(f"EXTRA      {new_root.name}/{f}")
    verdict = "identical" if not differ and not extra else "DIFFERENT"
    print(f"{verdict}  {new_root.name}: {len(files) - len(differ)} of {len(files)} files the same"
          f"{f', {len(extra)} only in the new' if extra else ''}")
    return 0 if verdict == "identical" else 1


if __name__ == "__main__":
    sys.exit(main())
