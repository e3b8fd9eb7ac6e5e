"""One composition root (locoplan/scenario.py): the rollout, the bench and the video build the
trial's Scenario, and sim/ and planning/ depend on it, not on experiment/."""

from __future__ import annotations

import ast
from pathlib import Path

import numpy as np

from locoplan.config import compose_config
from locoplan.planning.rollout import build
from locoplan.scenario import Scenario

PACKAGE = Path(__file__).resolve().parents[1] / "locoplan"


def _imports(path: Path) -> set[str]:
    mods = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.ImportFrom) and node.module:
            mods.add(node.module)
        elif isinstance(node, ast.Import):
            mods.update(a.name for a in node.names)
    return mods


def test_rollout_builds_the_trials_scenario():
    cfg = compose_config(["terrain=stepping_stones", "seed=3"])
    robot, hm, cm, planner, gait, rng = build(cfg)
    sc = Scenario(cfg)
    assert np.array_equal(hm.z, sc.heightmap.z) and np.array_equal(cm.total, sc.costmap.total)
    assert type(planner) is type(sc.planner) and gait == sc.gait
    assert rng.bit_generator.state == sc.rng.bit_generator.state
    assert robot.legs == sc.robot.legs


def test_sim_planning_and_the_root_do_not_import_experiment():
    for sub in ("sim", "planning"):
        for path in (PACKAGE / sub).glob("*.py"):
            bad = {m for m in _imports(path) if m.startswith("locoplan.experiment")}
            assert not bad, f"{path.name} imports {bad}"
    assert not {m for m in _imports(PACKAGE / "scenario.py") if m.startswith("locoplan.experiment")}
