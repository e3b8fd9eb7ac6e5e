"""Benchmark of the closed loop: real-time factor and the controller's time per tick."""

from __future__ import annotations

import time

import numpy as np


def bench_loop(sim_seconds: float = 10.0, overrides: tuple[str, ...] = ("terrain=flat",)) -> dict:
    """Walk sim_seconds [s] on the given scenario; print and return the loop's timing figures.

    real_time_factor: simulated time over wall time of the whole loop (simulation, controller,
    planner); control_us_*: the controller's compute time per tick [us].
    """
    from locoplan.config import compose_config
    from locoplan.experiment.trial import Scenario, run_trial

    cfg = compose_config([*overrides, f"sim.max_time={sim_seconds}", "terrain.goal_x=1000"])
    sc = Scenario(cfg)
    t0 = time.perf_counter()
    res = run_trial(cfg, None, scenario=sc)
    wall = time.perf_counter() - t0
    ctrl = np.asarray(res.get("_control_ms", []), dtype=float) * 1e3
    out = {
        "scenario": " ".join(overrides),
        "sim_time_s": res["sim_time_s"],
        "wall_time_s": wall,
        "real_time_factor": res["sim_time_s"] / wall,
        "control_rate_hz": float(cfg.controller.rate),
        "control_us_p50": float(np.median(ctrl)) if ctrl.size else float("nan"),
        "control_us_p95": float(np.percentile(ctrl, 95)) if ctrl.size else float("nan"),
        "replan_ms_p50": res["planning_ms_p50"],
        "outcome": res["reason"],
    }
    print(
        f"closed loop ({out['scenario']}, {cfg.planner.name}): {out['real_time_factor']:.1f}x "
        f"real time over {out['sim_time_s']:.1f} s simulated; controller "
        f"{out['control_us_p50']:.0f} us/tick p50, {out['control_us_p95']:.0f} us p95 at "
        f"{out['control_rate_hz']:.0f} Hz; replan p50 {out['replan_ms_p50']:.2f} ms"
    )
    return out
