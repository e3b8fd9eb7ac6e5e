"""The batch engine (locoplan/batch/) knows nothing of robots: none of its modules imports the
robot, its planning, control, simulation, terrain, perturbations, scenario or trial code, nor
locoplan's figures (locoplan/plots.py), and importing all of it loads none of them (nor MuJoCo,
Pinocchio or matplotlib). locoplan's trial reaches it through a TrialRunner
(locoplan/experiment/sweep.py)."""

from __future__ import annotations

import ast
from pathlib import Path

import pytest
from import_probe import modules_loaded_by_importing

PACKAGE = Path(__file__).resolve().parents[1] / "locoplan"
ROBOT_SIDE = ("robot", "planning", "control", "sim", "terrain", "perturb", "scenario",
              "experiment", "checks", "bench", "cli")
FORBIDDEN = tuple(f"locoplan.{m}" for m in ROBOT_SIDE)


def _imports(path: Path) -> set[str]:
    mods = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.ImportFrom) and node.module:
            mods.add(node.module)
            if node.module == "locoplan":  # from locoplan import robot
                mods.update(f"locoplan.{a.name}" for a in node.names)
        elif isinstance(node, ast.Import):
            mods.update(a.name for a in node.names)
    return mods


def _robot_side(mods: set[str]) -> set[str]:
    return {m for m in mods if m in FORBIDDEN or m.startswith(tuple(f + "." for f in FORBIDDEN))}


def test_no_batch_module_imports_robot_code():
    paths = sorted((PACKAGE / "batch").glob("*.py"))
    assert len(paths) >= 7  # __init__, status, grid, store, executors, progress, report, sweep
    for path in paths:
        assert not _robot_side(_imports(path)), f"batch/{path.name} imports robot code"
        assert "locoplan.plots" not in _imports(path), f"batch/{path.name} draws"


def test_the_boundary_check_sees_a_robot_import():
    assert _robot_side({"locoplan.planning.kernel", "locoplan.config"}) == {
        "locoplan.planning.kernel"}
    assert _robot_side({"locoplan.terrain", "locoplan.errors", "locoplan.terrainx"}) == {
        "locoplan.terrain"}


@pytest.mark.slow  # a subprocess importing the engine
def test_importing_the_whole_engine_loads_no_robot_code():
    mods = [f"locoplan.batch.{p.stem}" for p in sorted((PACKAGE / "batch").glob("*.py"))
            if p.stem != "__init__"]
    loaded = modules_loaded_by_importing(mods)
    assert set(mods) <= loaded
    assert not _robot_side(loaded)
    assert not {"mujoco", "pinocchio", "cma", "numba", "matplotlib", "locoplan.plots"} & loaded
