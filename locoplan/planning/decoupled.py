"""The decoupled baseline (planner=decoupled): W15's planner, the one the paper beat.

Footholds first: for each swing of the horizon, the best cell of the cost map inside the smaller
20 x 23.5 cm foothold region around the nominal foothold (the CoM on a straight line at the
commanded velocity, fixed nominal durations). Then the CoM: CMA-ES over the CoP variables only,
with those footholds fixed in the world and the durations fixed, on the same cost terms as the
coupled planner (the terrain term is then a constant).
"""

from __future__ import annotations

import numpy as np

from locoplan.planning import costs
from locoplan.planning.coupled import CoupledPlanner, Problem
from locoplan.planning.horizon import rot2
from locoplan.planning.plan import PlanState


class DecoupledPlanner(CoupledPlanner):
    """Footholds by a cost-map search, then CoP shifts by CMA-ES (durations nominal)."""

    free_T = False
    free_df = False

    def problem(self, state: PlanState, feet_seq=None, fixed_footholds=None) -> Problem:
        """Footholds searched on the cost map along the nominal CoM path, then fixed."""
        layout = self.layout(state)
        seq = self.nominal_feet(layout, state)
        sw = [j for j, leg in enumerate(layout.swing_leg) if leg is not None]
        fixed = np.full((layout.horizon, 2), np.nan)
        df = np.zeros((layout.horizon, 2))
        if sw:
            nom = np.array([seq[j + 1][layout.swing_leg[j]][:2] for j in sw])
            off = costs.best_offsets(self.cm, self.hm, nom, self.boxes.foothold,
                                     self.search_step, self.terrain_threshold, self.terrain_gain)
            fixed[sw] = nom + off
            df[sw] = off @ rot2(state.yaw)
        seq = self.nominal_feet(layout, state, df)
        pb = super().problem(state, feet_seq=seq)
        return Problem(pb.layout, pb.state, pb.u0, pb.xi_ref, fixed)
