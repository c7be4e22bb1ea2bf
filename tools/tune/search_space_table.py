#!/usr/bin/python3
"""Prints docs/tuning.md's table of the learners' search spaces from `auvlab plugins --json`, so the
page and the plugins' declarations have one source (tests/integration/python/test_tune.py checks that they agree).

Usage: tools/tune/search_space_table.py [AUVLAB_BINARY]   (default: $AUVLAB_BINARY, else build/bin/auvlab)
"""
import json
import os
import subprocess
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from auvlab_tune import search_space_markdown  # noqa: E402


def main(argv):
    here = os.path.dirname(os.path.abspath(__file__))
    binary = argv[0] if argv else os.environ.get("AUVLAB_BINARY",
                                                 os.path.join(here, "..", "..", "build", "bin", "auvlab"))
    out = subprocess.run([binary, "plugins", "--json"], check=True, capture_output=True, text=True).stdout
    sys.stdout.write(search_space_markdown(json.loads(out)))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
