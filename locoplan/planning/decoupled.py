"""The decoupled baselines: footholds first, then the CoM with footholds and timing fixed.

``planner=decoupled`` (:class:`DecoupledPlanner`) is W15 as published (paper.md section 11), the
planner the paper beat:

- its own gait timing, hand-set inside the published ranges (``planner.timing``: swing 0.5-0.7 s,
  four-leg stance 0.05-1.4 s), never optimized;
- footholds first: for each swing of the horizon, the best cell of the terrain cost map inside
  the 20 x 23.5 cm foothold region around the nominal foothold of a body moving along the
  commanded path at the commanded velocity with that timing; ties go to the nominal foothold.
  W15 searched with ARA* over body actions toward the goal; on a one-cycle horizon whose body
  path is the straight commanded one (no obstacles to go round in any of our terrains), that
  search reduces to this per-foothold choice (our reading, said in the config);
- then the CoM, with the footholds fixed in the world and the timing fixed: the CoP law of each
  phase minimizing the CoM accelerations (w_y = 1.5 w_x) with the ZMP (our CoP) inside the
  support polygon shrunk by 6 cm, and the DCM at the horizon end inside the final support polygon
  (the horizon can be stopped; W15 planned to the goal and so ended at rest). No velocity, step or
  terrain term: the footholds alone carry the robot forward. W15 solved this stage as a QP over
  quintic splines; we solve it on the cart-table model with the same CMA-ES as the coupled
  planner (its CoP variables only).

``planner=decoupled_v1`` is locoplan's first baseline, kept as an ablation: the same class with
the coupled planner's nominal timing, stability margin and cost terms (velocity tracking
included) in configs/planner/decoupled_v1.yaml.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from locoplan.control.params import ControllerParams
from locoplan.errors import ConfigError
from locoplan.planning import costs
from locoplan.planning.coupled import CoupledPlanner, Problem
from locoplan.planning.horizon import rot2
from locoplan.planning.params import CoupledParams
from locoplan.planning.plan import PlanState


class DecoupledPlanner(CoupledPlanner):
    """Footholds by a cost-map search, then the CoP by CMA-ES (durations fixed)."""

    def __init__(self, params: CoupledParams, robot, heightmap, costmap, gait,
                 rng: np.random.Generator, *, controller: ControllerParams):
        # footholds and timing are fixed before the CoM is planned
        if len(params.cadence) != 1:
            raise ConfigError(f"planner.cadence {list(params.cadence)}",
                              "expected one scale: a decoupled planner fixes its timing first")
        super().__init__(params, robot, heightmap, costmap, gait, rng, controller=controller,
                         free_footholds=False, free_durations=False)
        self._path_origin: tuple[float, np.ndarray] | None = None

    def body(self, state: PlanState) -> np.ndarray:
        """Where the body path puts the body now (2,) [m]. W15 planned the body path first and
        the footholds along it: here the path is the commanded one, walked at the commanded
        velocity from where and when the first plan started, whatever the CoM does (the CoM
        stage follows the footholds; nothing feeds the CoM back into them)."""
        if self._path_origin is None:
            self._path_origin = (float(state.t), np.asarray(state.com, float).copy())
        t0, x0 = self._path_origin
        return x0 + rot2(state.yaw)[:, 0] * self.gait.velocity * (float(state.t) - t0)

    def fixed_footholds(self, layout, state: PlanState) -> tuple[np.ndarray, np.ndarray]:
        """World footholds (H, 2) [m] (NaN rows for stance phases) and their offsets from the
        nominal footholds (H, 2) [m] (horizontal frame): the best cell of each swing's region,
        along the commanded path from :meth:`body` at the commanded velocity."""
        seq = self.nominal_feet(layout, replace(state, com=self.body(state)))
        sw = [j for j, leg in enumerate(layout.swing_leg) if leg is not None]
        fixed = np.full((layout.horizon, 2), np.nan)
        df = np.zeros((layout.horizon, 2))
        if sw:
            nom = np.array([seq[j + 1][layout.swing_leg[j]][:2] for j in sw])
            p = self.params
            off = costs.best_offsets(self.cm, self.hm, nom, p.bounds.foothold,
                                     p.foothold_search_step, p.terrain_threshold, p.terrain_gain)
            fixed[sw] = nom + off
            df[sw] = off @ rot2(state.yaw)
        return fixed, df

    def problem(self, state: PlanState, feet_seq=None, fixed_footholds=None, *,
                first: bool | None = None) -> Problem:
        """Footholds searched on the cost map along the commanded path, then fixed."""
        layout = self.layout(state, first, self.params.cadence[0])
        fixed, df = self.fixed_footholds(layout, state)
        seq = self.nominal_feet(layout, replace(state, com=self.body(state)), df)
        pb = super().problem(state, feet_seq=seq, first=first)
        return Problem(pb.layout, pb.state, pb.u0, pb.xi_ref, fixed)
