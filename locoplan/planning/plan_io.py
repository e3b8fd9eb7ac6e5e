"""plan.json and plan.png: what a sequence of executed plans did (footholds, CoM and CoP paths).

One schema for every plan.json: ``locoplan plan``'s, ``plan --no-sim``'s and a sweep's kept
trials' (experiment/artifacts.py writes it with :func:`plan_record`). It holds ``footholds``: a
list of {leg, x, y, z, t} in world coordinates [m], [s] (t is the touch-down time, the end of
the swing phase), ``planning_ms``: the time of every replan [ms], ``phases``: the executed
phase of every replan ({index, swing_leg, t_start, duration, cop0, cop_shift, com0, height,
cost}), and ``com`` / ``cop``: the planned paths sampled along the executed phases, rows
[t, x, y]; ``--no-sim`` adds its ``summary`` and ``edge_clearance``. NaN and inf are written
as null.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from locoplan import plots
from locoplan.outdir import atomic_write_text, to_json
from locoplan.planning.plan import PhasePlan

SAMPLES_PER_PHASE = 10


def plan_record(plans: list[PhasePlan], extra: dict[str, Any] | None = None) -> dict[str, Any]:
    """The plan.json content of the executed first phases of ``plans`` (in order)."""
    footholds, phases, com, cop = [], [], [], []
    for plan in plans:
        ph = plan.current
        if ph.swing_leg is not None and ph.foothold is not None:
            x, y, z = (float(c) for c in ph.foothold)
            footholds.append({"leg": ph.swing_leg, "x": x, "y": y, "z": z, "t": ph.t_end})
        phases.append({
            "index": ph.index, "swing_leg": ph.swing_leg, "t_start": ph.t_start,
            "duration": ph.duration, "cop0": ph.cop0.tolist(), "cop_shift": ph.cop_shift.tolist(),
            "com0": ph.com0.tolist(), "height": ph.height, "cost": plan.cost,
        })
        for t in np.linspace(ph.t_start, ph.t_end, SAMPLES_PER_PHASE, endpoint=False):
            com.append([float(t), *map(float, ph.com_state(t)[0])])
            cop.append([float(t), *map(float, ph.cop(t))])
    if plans:
        last = plans[-1].current
        com_end, _, cop_end = last.end()
        com.append([last.t_end, *map(float, com_end)])
        cop.append([last.t_end, *map(float, cop_end)])
    out: dict[str, Any] = {
        "footholds": footholds,
        "planning_ms": [float(p.planning_ms) for p in plans],
        "phases": phases,
        "com": com,
        "cop": cop,
    }
    if extra:
        out.update(extra)
    return out


def write_plan_json(path: str | Path, plans: list[PhasePlan],
                    extra: dict[str, Any] | None = None) -> dict[str, Any]:
    """Write plan.json for the executed first phases of ``plans``; returns what was written."""
    rec = plan_record(plans, extra)
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    atomic_write_text(path, to_json(rec))  # strict JSON (NaN as null), the one atomic writer
    return rec


def plot_plan(path: str | Path, record: dict[str, Any], costmap, margin: float = 0.5) -> None:
    """plan.png: footholds, CoP and CoM paths over the cost map, within ``margin`` [m] of the
    paths and footholds (drawn by locoplan/plots.py)."""
    hm = costmap.heightmap
    com = np.asarray(record["com"]).reshape(-1, 3)
    cop = np.asarray(record["cop"]).reshape(-1, 3)
    fh = record["footholds"]
    xs = [c[1] for c in record["com"]] + [f["x"] for f in fh]
    ys = [c[2] for c in record["com"]] + [f["y"] for f in fh]
    x0, x1 = (min(xs) - margin, max(xs) + margin) if xs else (hm.x_min, hm.x_max)
    y0, y1 = (min(ys) - margin, max(ys) + margin) if ys else (hm.y_min, hm.y_max)
    cost = plots.Grid(costmap.total, (hm.x_min, hm.x_max, hm.y_min, hm.y_max), "",
                      "terrain cost", {"cmap": "viridis", "vmin": 0, "vmax": 1})
    legs = {str(f["leg"]) for f in fh}
    footholds = {leg: np.array([(f["x"], f["y"]) for f in fh if f["leg"] == leg])
                 for leg in legs}
    fig = plots.plan_figure(cost, (x0, x1, y0, y1), com[:, 1:], cop[:, 1:], footholds)
    plots.save_png(fig, path, dpi=plots.PLAN_DPI)
