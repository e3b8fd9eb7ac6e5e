"""The files a trial leaves beside its config: trial.json, plan.json and pictures.

``locoplan plan`` writes them all (:func:`write_trial_artifacts`); a sweep writes plan.json and
the pictures of the trials it keeps (:func:`keep_trial_files`, ``sweep --keep``).
"""

from __future__ import annotations

import json
import time
from pathlib import Path

import numpy as np

from locoplan.experiment.pictures import PICTURES
from locoplan.outdir import atomic_write_text, to_json
from locoplan.planning.plan_io import plan_record


def write_json(path: Path, data: dict) -> None:
    """Write strict JSON (NaN and inf as null) atomically: temporary file, then rename."""
    atomic_write_text(Path(path), to_json(data))


def trial_json(res: dict) -> dict:
    """The public fields of a run_trial result (drops in-memory objects)."""
    return {k: v for k, v in res.items() if not k.startswith("_")}


def write_trial_artifacts(out_dir: Path, cfg, scenario, res: dict) -> None:
    """``locoplan plan``'s files beside config.yaml and trajectory.npz: trial.json, terrain.png,
    then what a sweep keeps (:func:`keep_trial_files`): plan.json, trial.png and side.png,
    drawn from the numbers as the files hold them (so ``locoplan show`` redraws them alike)."""
    from locoplan.terrain import write_terrain_picture

    out_dir = Path(out_dir)
    write_json(out_dir / "trial.json", trial_json(res))
    write_terrain_picture(scenario.costmap, out_dir / "terrain.png")
    _plan_and_pictures(cfg, out_dir, res, scenario)


def keep_trial_files(cfg, out_dir: Path, res: dict) -> dict:
    """What a sweep keeps of a trial (``sweep --keep``, as ``run_trial.keep``): plan.json,
    trial.png and side.png, written beside its trajectory.npz. Returns the fields it adds to
    the trial's record: ``keep_ms``, the time this took [ms]."""
    t0 = time.perf_counter()
    _plan_and_pictures(cfg, Path(out_dir), res, res["_scenario"])
    return {"keep_ms": round((time.perf_counter() - t0) * 1e3, 1)}


def _plan_and_pictures(cfg, out_dir: Path, res: dict, scenario) -> None:
    from locoplan.experiment.pictures import TrialData, load_seen_map, write_trial_pictures

    plan_text = to_json(plan_record(res.get("_plans", [])))  # planning/plan_io.py's schema
    atomic_write_text(out_dir / "plan.json", plan_text)
    with np.load(out_dir / "trajectory.npz") as z:
        traj = {k: z[k] for k in z.files}
    # the numbers as trial.json and plan.json hold them (NaN as null), as show reads them
    data = TrialData(json.loads(to_json(trial_json(res))), json.loads(plan_text), traj)
    write_trial_pictures(out_dir, data, scenario.heightmap, scenario.costmap,
                         fall_angle=scenario.sim.fall_angle, seen_map=load_seen_map(out_dir))


keep_trial_files.files = ("plan.json", *PICTURES)  # type: ignore[attr-defined]
"""The files :func:`keep_trial_files` writes: a rerun of the trial removes them first."""
