"""Imported by the sweep's fork server (executors.PRELOAD): loads the compiled planner objective
(numba's on-disk cache, about a second) once, so that every forked trial starts with it loaded.

Warming is an optimisation only: any failure here is swallowed (a trial then loads the kernel
itself), because an exception would kill the fork server and with it every trial.
"""

from __future__ import annotations


def warm() -> bool:
    """Evaluate the compiled objective once on a small flat-ground problem; True if it ran."""
    try:
        import numpy as np

        from locoplan.config import compose_config
        from locoplan.planning import kernel
        from locoplan.planning.coupled import CoupledPlanner
        from locoplan.planning.rollout import start_state
        from locoplan.scenario import Scenario

        cfg = compose_config(["terrain=flat", "planner=coupled"])
        sc = Scenario(cfg)
        planner = sc.planner
        assert isinstance(planner, CoupledPlanner)  # planner=coupled
        state = start_state(sc.robot, sc.heightmap, sc.gait, float(cfg.planner.stability_margin))
        pb = planner.problem(state)
        kernel.objective(pb.u0[None, :], np.zeros(1), planner.kernel_problem(pb))
        return True
    except Exception:  # noqa: BLE001 -- see the module docstring
        return False


WARMED = warm()
