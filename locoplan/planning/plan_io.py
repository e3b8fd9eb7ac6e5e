"""plan.json and plan.png: what a sequence of executed plans did (footholds, CoM and CoP paths).

One schema for every plan.json: ``locoplan plan``'s, ``plan --no-sim``'s and a sweep's kept
trials' (experiment/artifacts.py writes it with :func:`plan_record`). It holds ``footholds``: a
list of {leg, x, y, z, t} in world coordinates [m], [s] (t is the touch-down time, the end of
the swing phase), ``planning_ms``: the time of every replan [ms], ``phases``: the executed
phase of every replan ({index, swing_leg, t_start, duration, cop0, cop_shift, com0, height,
cost}), and ``com`` / ``cop``: the planned paths sampled along the executed phases, rows
[t, x, y]; ``--no-sim`` adds its ``summary`` and ``edge_clearance``. NaN and inf are written as null.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from locoplan.outdir import atomic_write_text, to_json, write_figure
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
    """plan.png: footholds, CoP and CoM paths over the cost map (matplotlib, Agg)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    hm = costmap.heightmap
    com = np.asarray(record["com"]).reshape(-1, 3)
    cop = np.asarray(record["cop"]).reshape(-1, 3)
    fh = record["footholds"]
    xs = [c[1] for c in record["com"]] + [f["x"] for f in fh]
    ys = [c[2] for c in record["com"]] + [f["y"] for f in fh]
    x0, x1 = (min(xs) - margin, max(xs) + margin) if xs else (hm.x_min, hm.x_max)
    y0, y1 = (min(ys) - margin, max(ys) + margin) if ys else (hm.y_min, hm.y_max)
    fig, ax = plt.subplots(figsize=(max(6.0, 2.5 * (x1 - x0)), max(3.0, 2.5 * (y1 - y0))))
    im = ax.imshow(costmap.total, origin="lower", cmap="viridis", vmin=0, vmax=1,
                   extent=(hm.x_min, hm.x_max, hm.y_min, hm.y_max), interpolation="nearest")
    fig.colorbar(im, ax=ax, label="terrain cost")
    ax.plot(com[:, 1], com[:, 2], "w-", lw=1.5, label="CoM")
    ax.plot(cop[:, 1], cop[:, 2], "r-", lw=1.0, label="CoP")
    colors = {"lf": "tab:orange", "rf": "tab:pink", "lh": "tab:cyan", "rh": "white"}
    for leg, c in colors.items():
        pts = [(f["x"], f["y"]) for f in fh if f["leg"] == leg]
        if pts:
            a = np.array(pts)
            ax.plot(a[:, 0], a[:, 1], "o", mfc="none", mec=c, ms=7, mew=1.5, label=leg)
    ax.set_xlim(x0, x1)
    ax.set_ylim(y0, y1)
    ax.set_aspect("equal")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.legend(loc="upper right", fontsize=7, ncol=3)
    fig.tight_layout()
    write_figure(fig, path, dpi=120)
    plt.close(fig)
