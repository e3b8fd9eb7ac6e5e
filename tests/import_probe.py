"""For the tests of what importing a module loads: a fresh interpreter imports them and reports
every module it then holds (test_batch_boundary.py, test_plots.py)."""

from __future__ import annotations

import json
import subprocess
import sys
from collections.abc import Sequence
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]


def modules_loaded_by_importing(mods: Sequence[str]) -> set[str]:
    """The names in ``sys.modules`` of a new Python process after it imports ``mods``."""
    code = (f"import importlib, json, sys\nfor m in {list(mods)!r}: importlib.import_module(m)\n"
            "print(json.dumps(sorted(sys.modules)))")
    out = subprocess.run([sys.executable, "-c", code], check=True, capture_output=True,
                         text=True, cwd=REPO).stdout
    return set(json.loads(out))
