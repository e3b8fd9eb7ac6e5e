"""Plan-only mode (``locoplan plan --no-sim``): replan phase after phase, the state following the
plan exactly (a kinematic rollout), and write plan.json and plan.png.

Also the foothold check of the Done-when criterion: the clearance of a foothold from the edge of
the surface it stands on, measured on the height map.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from locoplan.planning import support
from locoplan.planning.gait import Gait
from locoplan.planning.plan import PhasePlan, PlanState
from locoplan.planning.plan_io import plot_plan, write_plan_json

EDGE_STEP = 0.01  # [m] a height change above this is an edge (our choice)


def first_support_point(gait: Gait, feet: dict, margin: float) -> NDArray:
    """Where to put the CoM, while standing, before the first swing: the centroid of the
    intersection of the first two phases' supports, shrunk by the stability margin [m]."""
    a = np.array([v[:2] for k, v in feet.items() if k != gait.swing_leg(0)])
    b = np.array([v[:2] for k, v in feet.items() if k != gait.swing_leg(1)])
    return support.safe_centroid(a, b, margin)


def start_state(robot, heightmap, gait: Gait, margin: float) -> PlanState:
    """The state the trial's first plan starts from: standing at the terrain's start with the
    feet at the nominal offsets on the ground, the CoM (and CoP) already shifted, at rest, to
    the first support point (the trial does this during ``sim.settle_time``); the first phase
    planned is the cycle's first."""
    sx, sy = heightmap.start
    feet = {}
    for leg, f in robot.nominal_feet.items():
        x, y = sx + float(f[0]), sy + float(f[1])
        feet[leg] = np.array([x, y, float(heightmap.height(x, y))])
    xy = first_support_point(gait, feet, margin)
    return PlanState(t=0.0, com=xy.copy(), com_vel=np.zeros(2), cop=xy.copy(), feet=feet,
                     phase=0, yaw=0.0, lateral_ref=float(sy))


def edge_clearance(heightmap, x: NDArray, y: NDArray, radius: float = 0.1) -> NDArray:
    """Distance [m] from each point (x, y) to the edge of the surface under it, (k,).

    The edge lies halfway between the last grid node at the point's height (within EDGE_STEP)
    and the first node that is not; nodes up to ``radius`` away are searched (``radius`` if no
    edge is nearer). A point over a hole has clearance 0.
    """
    x, y = np.atleast_1d(np.asarray(x, float)), np.atleast_1d(np.asarray(y, float))
    res = heightmap.resolution
    n = int(np.ceil(radius / res)) + 1
    out = np.empty(len(x))
    for k in range(len(x)):
        ix = np.round((x[k] - heightmap.origin[0]) / res) + np.arange(-n, n + 1)
        iy = np.round((y[k] - heightmap.origin[1]) / res) + np.arange(-n, n + 1)
        gx = heightmap.origin[0] + ix * res
        gy = heightmap.origin[1] + iy * res
        X, Y = np.meshgrid(gx, gy)
        z0 = float(heightmap.height(x[k], y[k]))
        Z = heightmap.height(X, Y)
        d = np.hypot(X - x[k], Y - y[k])
        edge = (np.abs(Z - z0) > EDGE_STEP) & (d <= radius)
        out[k] = min(radius, float(d[edge].min()) - res / 2) if edge.any() else radius
        if bool(heightmap.is_hole(x[k], y[k])):
            out[k] = 0.0
    return np.maximum(out, 0.0)


HOLE_EXAMPLES = 3
"""How many footholds in holes trial.json and plan.json list by position."""


def footholds_in_holes(heightmap, plans: list[PhasePlan]) -> dict[str, Any]:
    """The executed phases' planned footholds whose ground is a hole (``is_hole``): their count
    ``foothold_in_hole`` and the first few ``foothold_in_hole_at`` ([x, y, z] [m], 3 decimals)."""
    fh = np.array([p.current.foothold for p in plans if p.current.foothold is not None],
                  dtype=float).reshape(-1, 3)
    bad = fh[heightmap.is_hole(fh[:, 0], fh[:, 1])] if len(fh) else fh
    return {"foothold_in_hole": len(bad),
            "foothold_in_hole_at": np.round(bad[:HOLE_EXAMPLES], 3).tolist()}


CONSTRAINT_TERMS = ("holes", "stability", "pendulum", "capture", "region", "reach",
                    "swing_speed", "clearance", "next_swing")
"""The soft constraints among the planner's cost terms (configs/planner/coupled.yaml's
weights): what a plan should not violate, as against what it trades off (durations, step
length, velocity, energy, terrain cost)."""

INFEASIBLE_COST = 100.0
"""A chosen plan whose weighted soft-constraint cost exceeds this is counted as infeasible by
:func:`plan_violations` (our choice: 1 cm of violation at the constraint weight of 10 000 per
metre, or one tenth of a foothold in a hole; the median plan on paper_stones costs about 8 in
all). A diagnostic only: it changes no plan and no score."""


def plan_violations(plans: list[PhasePlan], weights: Mapping[str, float] | None
                    ) -> dict[str, float]:
    """How far the plans chosen at the replans violate their soft constraints, as the planner
    priced them (each plan's ``info["terms"]`` times ``weights``, the planner's): the largest
    weighted soft-constraint cost of a chosen plan, ``plan_violation_max``, and the number of
    replans over :data:`INFEASIBLE_COST`, ``infeasible_replans``. The terms cover the whole
    horizon, phases replanned before they run included, so a trial that succeeds can have many
    (README.md, trial.json's fields). NaN for a planner whose plans carry no terms (the nominal
    one) or without replans."""
    costs = [sum(weights.get(k, 0.0) * p.info["terms"].get(k, 0.0) for k in CONSTRAINT_TERMS)
             for p in plans if weights is not None and "terms" in p.info]
    if not costs:
        return {"plan_violation_max": math.nan, "infeasible_replans": math.nan}
    return {"plan_violation_max": float(max(costs)),
            "infeasible_replans": int(sum(c > INFEASIBLE_COST for c in costs))}


def planner_weights(planner) -> Mapping[str, float] | None:
    """The cost terms' weights a planner plans with (its ``params.weights``), or None."""
    return getattr(getattr(planner, "params", None), "weights", None)


def hole_warning(holes: dict[str, Any]) -> str | None:
    """The one stderr line for footholds in holes, or None when there are none."""
    n = holes["foothold_in_hole"]
    if not n:
        return None
    at = ", ".join(f"({x:.2f}, {y:.2f})" for x, y, _ in holes["foothold_in_hole_at"])
    return (f"warning: {n} planned foothold{'s' if n > 1 else ''} in a hole (ground below "
            f"terrain.hole_below), at {at}"
            f"{' ...' if n > len(holes['foothold_in_hole_at']) else ''}")


def build(cfg):
    """(robot, heightmap, costmap, planner, gait, rng) of the trial's :class:`Scenario` for cfg
    (locoplan/scenario.py), the planner planning on the true map: ``errors.map`` is a trial's,
    whose perceived map is rebuilt as the robot walks (with it off, the trial's planner plans
    on these very maps)."""
    from locoplan.scenario import Scenario

    sc = Scenario(cfg)
    sc.planner.set_map(sc.heightmap, sc.costmap)
    return sc.robot, sc.heightmap, sc.costmap, sc.planner, sc.gait, sc.rng


def rollout_plans(cfg, max_phases: int = 200) -> tuple[list[PhasePlan], Any]:
    """Replan from the start until the CoM passes the goal (or ``max_phases``); returns the
    plans (one per executed phase) and the cost map."""
    plans, cm, _ = _rollout(cfg, max_phases)
    return plans, cm


def _rollout(cfg, max_phases: int) -> tuple[list[PhasePlan], Any, Any]:
    """:func:`rollout_plans`, and the planner that made the plans."""
    robot, hm, cm, planner, gait, _ = build(cfg)
    state = start_state(robot, hm, gait, planner.stability_margin)
    plans: list[PhasePlan] = []
    while len(plans) < max_phases and state.com[0] < hm.goal_x:
        plan = planner.plan(state)
        plans.append(plan)
        state = plan.next_state()
        state = PlanState(t=state.t, com=state.com, com_vel=state.com_vel, cop=state.cop,
                          feet=state.feet, phase=state.phase, yaw=0.0,
                          lateral_ref=float(hm.start[1]))
    return plans, cm, planner


def rollout(cfg, out_dir: str | Path, max_phases: int = 200) -> dict[str, Any]:
    """Plan the whole course kinematically; write plan.json and plan.png into out_dir.

    Returns a summary: reached (bool: the CoM passes the goal and no planned foothold is in a
    hole), detail (why, in words), foothold_in_hole and foothold_in_hole_at, phases, distance [m],
    duration [s], velocity [m/s], planning_ms median / p95 / max, the smallest foothold edge
    clearance [m], paths written.
    """
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    plans, cm, planner = _rollout(cfg, max_phases)
    hm = cm.heightmap
    last = plans[-1].current
    x_end, _, _ = last.end()
    fh = [ph.foothold for ph in (p.current for p in plans) if ph.foothold is not None]
    clear = edge_clearance(hm, *np.array(fh)[:, :2].T) if fh else np.zeros(0)
    ms = np.array([p.planning_ms for p in plans])
    holes = footholds_in_holes(hm, plans)
    passed = bool(x_end[0] >= hm.goal_x)
    if not passed:
        detail = f"the CoM ends at x {x_end[0]:.2f} m, before the goal x {hm.goal_x:.2f} m"
    elif holes["foothold_in_hole"]:
        detail = (f"the CoM passes the goal, but {holes['foothold_in_hole']} foothold(s) are in "
                  "a hole: a foot there steps into a gap")
    else:
        detail = f"the CoM passes the goal x {hm.goal_x:.2f} m, every foothold on solid ground"
    summary = {
        "planner": str(cfg.planner.name),
        "seed": int(cfg.seed),
        "reached": passed and not holes["foothold_in_hole"],
        "detail": detail,
        **holes,
        "phases": len(plans),
        "distance": float(x_end[0] - hm.start[0]),
        "duration": float(last.t_end),
        "velocity": float((x_end[0] - hm.start[0]) / last.t_end),
        "planning_ms_median": float(np.median(ms)),
        "planning_ms_p95": float(np.percentile(ms, 95)),
        "planning_ms_max": float(ms.max()),
        "min_edge_clearance": float(clear.min()) if len(clear) else None,
        **plan_violations(plans, planner_weights(planner)),
    }
    rec = write_plan_json(out / "plan.json", plans, {"summary": summary,
                                                     "edge_clearance": clear.tolist()})
    plot_plan(out / "plan.png", rec, cm)
    summary["plan_json"] = str(out / "plan.json")
    summary["plan_png"] = str(out / "plan.png")
    return summary
