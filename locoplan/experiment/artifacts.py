"""The files a trial leaves beside its config: trial.json, plan.json, terrain.png, trial.png."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from locoplan.experiment.store import atomic_write_text, to_json


def plan_record(plans) -> dict:
    """plan.json: every executed phase's foothold {leg, x, y, z, t} and every replan's time."""
    footholds, phases = [], []
    for p in plans:
        ph = p.current
        if ph.swing_leg is not None and ph.foothold is not None:
            x, y, z = (float(v) for v in ph.foothold)
            footholds.append({"leg": ph.swing_leg, "x": x, "y": y, "z": z, "t": float(ph.t_end)})
        phases.append({
            "index": int(ph.index), "swing_leg": ph.swing_leg, "t_start": float(ph.t_start),
            "duration": float(ph.duration), "cop0": [float(v) for v in ph.cop0],
            "cop_shift": [float(v) for v in ph.cop_shift], "com0": [float(v) for v in ph.com0],
        })
    return {
        "footholds": footholds,
        "planning_ms": [float(p.planning_ms) for p in plans],
        "phases": phases,
    }


def write_json(path: Path, data: dict) -> None:
    """Write strict JSON (NaN and inf as null) atomically: temporary file, then rename."""
    atomic_write_text(Path(path), to_json(data))


def trial_json(res: dict) -> dict:
    """The public fields of a run_trial result (drops in-memory objects)."""
    return {k: v for k, v in res.items() if not k.startswith("_")}


def write_trial_artifacts(out_dir: Path, cfg, scenario, res: dict) -> None:
    from locoplan.terrain import write_terrain_picture

    out_dir = Path(out_dir)
    write_json(out_dir / "trial.json", trial_json(res))
    plans = res.get("_plans", [])
    write_json(out_dir / "plan.json", plan_record(plans))
    write_terrain_picture(scenario.costmap, out_dir / "terrain.png")
    write_trial_picture(out_dir / "trial.png", scenario, plans, res)


def write_trial_picture(path: Path, scenario, plans, res: dict) -> None:
    """Top view: cost map, planned footholds (x), actual touch-downs (o), the CoM path."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    hm, cm = scenario.heightmap, scenario.costmap
    fig = Figure(figsize=(10, 4))
    FigureCanvasAgg(fig)
    ax = fig.add_subplot(1, 1, 1)
    ext = (hm.x_min, hm.x_max, hm.y_min, hm.y_max)
    ax.imshow(cm.total, origin="lower", extent=ext, cmap="viridis", vmin=0, vmax=1)
    for p in plans:
        ph = p.current
        if ph.foothold is not None:
            ax.plot(ph.foothold[0], ph.foothold[1], "rx", ms=5)
    td = res.get("_touchdowns", [])
    if td:
        a = np.array([t[1] for t in td])
        ax.plot(a[:, 0], a[:, 1], "wo", ms=4, mfc="none")
    com = res.get("_com_path")
    if com is not None and len(com):
        ax.plot(com[:, 0], com[:, 1], "w-", lw=1)
    ax.axvline(hm.goal_x, color="c", ls="--")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_title(f"{res['reason']}: {res['distance_m']:.2f} m, {res['mean_velocity_mps']:.3f} m/s")
    ax.set_aspect("equal")
    fig.savefig(path, dpi=100, bbox_inches="tight")
