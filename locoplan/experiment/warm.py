"""Imported by the sweep's fork server (executors.PRELOAD): imports the planner's modules (and
pinocchio, which a trial's robot model imports) and loads the compiled planner objective
(numba's on-disk cache, about half a second) once, so that every forked trial starts with them
loaded. The kernel (the objective and the guess's foothold checks) is loaded by one call each on
:func:`~locoplan.planning.kernel.warm_problem`, a tiny problem of the planner's argument types:
no config is composed and no scenario built (about 0.5 s of CPU less on the first trial's path).

Warming is an optimisation only: any failure here is swallowed (a trial then loads the kernel
itself), because an exception would kill the fork server and with it every trial.
"""

from __future__ import annotations


def warm() -> bool:
    """Import what a trial's planner imports and evaluate the compiled objective once; True if
    it ran."""
    try:
        import numpy as np
        import pinocchio  # noqa: F401 -- robot.model.load_robot's, 0.1 s of every trial's start

        import locoplan.planning.coupled
        import locoplan.planning.rollout
        import locoplan.scenario  # noqa: F401 -- imported for the trials forked after this
        from locoplan.planning import kernel

        kp = kernel.warm_problem()
        kernel.objective(np.full((1, 2), 0.3), np.zeros(1), kp)
        # and the initial guess's compiled foothold checks (about 10 ms a trial to load)
        kernel.foothold_checks(0, np.zeros((1, 3)), np.zeros(2), kp.feet, 0.45, 0.3, kp.R,
                               (kp.z, kp.zfoot, kp.zleg, kp.cost, kp.zleg_tiles), kp.grid,
                               kp.hips, kernel.range_sectors(kp.hips), kp.params)
        # and the compiled map lookup (terrain/heightmap.bilinear): a height map's float64
        # grid and a cost map's float32 one, read-only as both are
        from locoplan.terrain.heightmap import bilinear

        for dtype in (np.float64, np.float32):
            grid = np.zeros((2, 2), dtype)
            grid.flags.writeable = False
            bilinear(grid, (0.0, 0.0), 1.0, 0.5, 0.5)
        return True
    except Exception:  # noqa: BLE001 -- see the module docstring
        return False


WARMED = warm()
