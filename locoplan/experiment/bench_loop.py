"""Benchmark of the closed loop: real-time factor, the time of one control tick and its split.

The tick's parts are timed by wrapping, for the benchmark's run only, the methods the trial
loop calls (the executor's reference, the controller's compute and CoM state, the simulator's
steps, the outcome checks, the planner); a normal trial carries no timing code beyond its own.
A tick is the wall time from the end of one ``Simulation.step`` (or ``step_each``, the servo
loop's) call to the end of the next:
everything the loop does per control period, a replan included when one falls in it.
"""

from __future__ import annotations

import time
from collections import defaultdict
from contextlib import contextmanager

import numpy as np

COMPONENTS = {
    "executor": ("locoplan.control.executor", "PhaseExecutor", "reference"),
    "controller": ("locoplan.control.wbc", "WholeBodyController", "compute"),
    "com_state": ("locoplan.control.wbc", "WholeBodyController", "com_state"),
    "physics": ("locoplan.sim.mujoco_sim", "Simulation", "step"),
    "outcome": ("locoplan.experiment.outcome", "OutcomeMonitor", "check"),
    "contacts": ("locoplan.experiment.outcome", "OutcomeMonitor", "foot_contacts"),
}
"""Component -> (module, class, method) timed per call."""
ALSO = [("physics", "locoplan.sim.mujoco_sim", "Simulation", "step_each")]
"""More methods timed as a component's: the physics steps of the servo loop (its per-step joint
PD included; controller.servo_loop)."""
PLANNERS = ("coupled.CoupledPlanner", "decoupled.DecoupledPlanner", "nominal.NominalPlanner")


@contextmanager
def _timed(spent: dict[str, list[float]], ticks: list[float]):
    """Wrap every COMPONENTS method (and the planners' plan) to add its call's wall time [s]
    to spent[name]; the end of every physics call appends a timestamp to ticks."""
    import importlib

    targets = [(name, *spec) for name, spec in COMPONENTS.items()] + ALSO
    targets += [("planner", f"locoplan.planning.{p.split('.')[0]}", p.split(".")[1], "plan")
                for p in PLANNERS]
    saved = []
    for name, mod, cls_name, meth in targets:
        cls = getattr(importlib.import_module(mod), cls_name)
        if meth not in cls.__dict__:
            continue  # inherited: timed where it is defined
        orig = cls.__dict__[meth]

        def wrapper(*a, _orig=orig, _name=name, **k):
            t0 = time.perf_counter()
            try:
                return _orig(*a, **k)
            finally:
                t1 = time.perf_counter()
                spent[_name].append(t1 - t0)
                if _name == "physics":
                    ticks.append(t1)

        saved.append((cls, meth, orig))
        setattr(cls, meth, wrapper)
    try:
        yield
    finally:
        for cls, meth, orig in saved:
            setattr(cls, meth, orig)


def bench_loop(sim_seconds: float = 10.0, overrides: tuple[str, ...] = ("terrain=flat",),
               endless: bool = True) -> dict:
    """Walk sim_seconds [s] on the given scenario (endless: its goal moved out of reach; else
    the trial may end earlier, at its goal); print and return the loop's timing figures.

    real_time_factor: simulated time over wall time of the whole loop (simulation, controller,
    planner); tick_us_p50/p95: one control tick's wall time [us]; split_us_per_tick: each
    component's mean time per tick [us] (``other``: the loop's own bookkeeping and logging);
    control_us_*: the executor's reference plus the controller's compute per tick [us].
    """
    from locoplan.config import compose_config
    from locoplan.experiment.trial import run_trial
    from locoplan.scenario import Scenario

    extra = ["terrain.goal_x=1000"] if endless else []
    cfg = compose_config([*overrides, f"sim.max_time={sim_seconds}", *extra])
    sc = Scenario(cfg)
    spent: dict[str, list[float]] = defaultdict(list)
    ticks: list[float] = []
    with _timed(spent, ticks):
        t0 = time.perf_counter()
        res = run_trial(cfg, None, scenario=sc)
        wall = time.perf_counter() - t0
    tick_us = np.diff(ticks) * 1e6
    n = max(len(ticks), 1)
    split = {k: 1e6 * float(np.sum(spent.get(k, []))) / n for k in (*COMPONENTS, "planner")}
    split["other"] = max(0.0, float(np.mean(tick_us)) - sum(split.values())) if tick_us.size \
        else float("nan")
    ctrl = np.asarray(res.get("_control_ms", []), dtype=float) * 1e3
    out = {
        "scenario": " ".join(overrides) or "default",
        "sim_time_s": res["sim_time_s"],
        "wall_time_s": wall,
        "real_time_factor": res["sim_time_s"] / wall,
        "control_rate_hz": sc.controller.rate,
        "ticks": len(ticks),
        "tick_us_p50": float(np.median(tick_us)) if tick_us.size else float("nan"),
        "tick_us_p95": float(np.percentile(tick_us, 95)) if tick_us.size else float("nan"),
        "split_us_per_tick": split,
        "control_us_p50": float(np.median(ctrl)) if ctrl.size else float("nan"),
        "control_us_p95": float(np.percentile(ctrl, 95)) if ctrl.size else float("nan"),
        "replan_ms_p50": res["planning_ms_p50"],
        "replan_ms_p95": res["planning_ms_p95"],
        "outcome": res["reason"],
    }
    parts = ", ".join(f"{k} {v:.0f}" for k, v in split.items())
    print(
        f"closed loop ({out['scenario']}, {cfg.planner.name}): {out['real_time_factor']:.1f}x "
        f"real time over {out['sim_time_s']:.1f} s simulated; tick {out['tick_us_p50']:.0f} us "
        f"p50, {out['tick_us_p95']:.0f} us p95 at {out['control_rate_hz']:.0f} Hz "
        f"(us per tick: {parts}); replan p50 {out['replan_ms_p50']:.1f} ms"
    )
    return out
