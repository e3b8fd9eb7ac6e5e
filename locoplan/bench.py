"""``locoplan bench``: replan time of each planner, and the cost reached against evaluations.

Replan time: a kinematic rollout (plan-only mode) over the default stepping stones, every
replan timed (median and 95th percentile [ms]). Cost against evaluations: from states of that
rollout, CMA-ES with a large budget, the best cost found after a given number of evaluations
(mean over the states). Warm start: the coupled planner with ``planner.warm_start=true``.
Set OPENBLAS_NUM_THREADS=1 to measure one core (BLAS threads slow cma's small eigen-solves).
"""

from __future__ import annotations

import json
from dataclasses import replace
from pathlib import Path
from typing import Any

import numpy as np

from locoplan.config import compose_config
from locoplan.planning.optimizer import minimize
from locoplan.planning.rollout import build, edge_clearance, rollout_plans

CHECKPOINTS = (50, 100, 200, 400, 800, 1600, 3200)


def _replan_stats(overrides: list[str]) -> tuple[dict[str, Any], list]:
    cfg = compose_config(overrides)
    plans, cm = rollout_plans(cfg)
    ms = np.array([p.planning_ms for p in plans])
    fh = np.array([p.current.foothold[:2] for p in plans if p.current.foothold is not None])
    clear = edge_clearance(cm.heightmap, fh[:, 0], fh[:, 1])
    last = plans[-1].current
    stats = {
        "replans": len(plans),
        "median_ms": float(np.median(ms)),
        "p95_ms": float(np.percentile(ms, 95)),
        "mean_cost": float(np.mean([p.cost for p in plans])),
        "velocity": float(last.end()[0][0] / last.t_end),
        "min_edge_clearance": float(clear.min()),
        "evaluations_median": float(np.median([p.info["evaluations"] for p in plans])),
    }
    return stats, plans


def _cost_vs_evaluations(overrides: list[str], plans: list, n_states: int = 6) -> dict[int, float]:
    """Mean best cost after each checkpoint of evaluations, from n_states rollout states."""
    cfg = compose_config(overrides)
    _, _, _, planner, _, _ = build(cfg)
    picks = np.linspace(1, len(plans) - 1, n_states).astype(int)
    curves = []
    planner.free_start_cop = False  # mid-course states: the CoP is continuous
    settings = replace(planner.settings, patience=10**6,
                       max_iter=max(CHECKPOINTS) // planner.settings.popsize + 1)
    for k in picks:
        state = replace(plans[k - 1].next_state(), lateral_ref=float(cfg.terrain.start[1]))
        pb = planner.problem(state)

        def objective(z, pb=pb):
            u, excess = pb.layout.unscale(z, pb.u0)
            return planner.evaluate(u, pb, excess)[0]

        res = minimize(objective, pb.layout.scale(pb.u0), settings, 0, planner.stds(pb.layout))
        ev = np.array([h[0] for h in res.history])
        f = np.array([h[1] for h in res.history])
        curves.append([f[ev <= c][-1] for c in CHECKPOINTS])
    return {c: float(v) for c, v in zip(CHECKPOINTS, np.mean(curves, axis=0))}


def bench_planners(out_dir: str | Path | None = None, terrain: str = "stepping_stones",
                   seed: int = 0) -> dict[str, Any]:
    """Run the benchmark, print a table, write bench.json into out_dir (if given)."""
    runs = {
        "coupled": ["planner=coupled"],
        "coupled_warm": ["planner=coupled", "planner.warm_start=true"],
        "decoupled": ["planner=decoupled"],
    }
    result: dict[str, Any] = {}
    for name, ov in runs.items():
        ov = [f"terrain={terrain}", f"seed={seed}", *ov]
        stats, plans = _replan_stats(ov)
        if name != "coupled_warm":
            stats["cost_vs_evaluations"] = _cost_vs_evaluations(ov, plans)
        result[name] = stats
    head = f"{'planner':<14}{'median ms':>10}{'p95 ms':>9}{'evals':>7}{'mean cost':>11}"
    head += f"{'v [m/s]':>9}{'clear [m]':>10}"
    print(head)
    for name, s in result.items():
        print(f"{name:<14}{s['median_ms']:>10.1f}{s['p95_ms']:>9.1f}"
              f"{s['evaluations_median']:>7.0f}{s['mean_cost']:>11.2f}{s['velocity']:>9.3f}"
              f"{s['min_edge_clearance']:>10.3f}")
    print("best cost after N evaluations (mean over states):")
    print(f"{'planner':<14}" + "".join(f"{c:>9}" for c in CHECKPOINTS))
    for name, s in result.items():
        if "cost_vs_evaluations" in s:
            print(f"{name:<14}" + "".join(f"{v:>9.2f}" for v in s["cost_vs_evaluations"].values()))
    if out_dir is not None:
        out = Path(out_dir)
        out.mkdir(parents=True, exist_ok=True)
        (out / "bench.json").write_text(json.dumps(result, indent=1))
    return result
