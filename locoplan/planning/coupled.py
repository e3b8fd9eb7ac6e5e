"""The coupled planner (paper.md sections 3, 4, 6): CMA-ES over durations, CoP variables and
footholds of one receding horizon, every generation rolled out in one vectorized call.

Per replan: the foothold region of each swing is searched on the cost map (initial footholds);
a DCM reference gives the initial CoP law (:meth:`CoupledPlanner.reference`); CMA-ES
(planning/optimizer.py) then minimizes the weighted cost terms (planning/costs.py) of S(U)
(planning/horizon.py). The decoupled baseline (planning/decoupled.py) reuses all of it.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, replace
from typing import TYPE_CHECKING, cast

import numpy as np
from numpy.typing import NDArray

from locoplan.control.params import ControllerParams
from locoplan.planning import cart_table, costs, support
from locoplan.planning.gait import Gait
from locoplan.planning.horizon import (
    CCW,
    HorizonModel,
    SwingShape,
    Trajectory,
    neutral_lead,
    rot2,
)
from locoplan.planning.optimizer import CMASettings, minimize
from locoplan.planning.params import CoupledParams
from locoplan.planning.plan import Phase, PhasePlan, PlanState
from locoplan.planning.variables import Layout, make_layout

if TYPE_CHECKING:
    from locoplan.planning import kernel
# The compiled kernel (and numba, 0.3-0.5 s to import) is imported where a plan is made, not
# here: building a planner to check a config (a sweep's parent validates every grid point)
# does not need it.


def _readonly(a: NDArray) -> NDArray:
    """A C-contiguous read-only float64 view or copy of a map grid: every terrain's grids then
    have one type for the compiled kernel (a broadcast flat map's copy would be writable, a
    HeightMap's own grid is read-only), so one compiled version serves all (kernel.warm_problem).
    """
    c = np.ascontiguousarray(a, dtype=np.float64)
    if c.flags.writeable:
        c = c.view()
        c.setflags(write=False)
    return c


def _costed(a: NDArray | None) -> NDArray:
    """A Trajectory field that only a rollout with costs=True fills in."""
    if a is None:
        raise ValueError("Trajectory: cost terms need a rollout with costs=True")
    return a


@dataclass(frozen=True)
class Problem:
    """One replan: the variables, the state, the fixed values of u (n,), the reference the
    CoP entries are relative to (xi_ref (H, 2) [m], None when they are plain shifts dp), the
    decoupled planner's fixed footholds and the anchors (H, 2) [m] the foothold shifts are
    relative to (None: each candidate's own foothold rule point)."""

    layout: Layout
    state: PlanState
    u0: NDArray
    xi_ref: NDArray | None = None
    fixed_footholds: NDArray | None = None
    anchors: NDArray | None = None


class CoupledPlanner:
    """Receding-horizon CMA-ES over durations, CoP shifts and footholds (planner=coupled).

    plan(state) optimizes ``planner.horizon`` phases from the state and returns them all; the
    trial executes phases[0] and replans at its end.
    """

    def __init__(self, params: CoupledParams, robot, heightmap, costmap, gait: Gait,
                 rng: np.random.Generator, *, controller: ControllerParams,
                 free_footholds: bool = True, free_durations: bool | None = None):
        """params: the planner group's checked values (:class:`CoupledParams`, built by the
        factory); controller: the run's controller parameters (the model of the executed swing
        and trunk attitude); free_footholds: the foothold shifts are CMA-ES variables (False:
        the footholds are fixed before the CoM is planned, the decoupled baseline);
        free_durations: the phase durations are (None: ``params.free_durations``)."""
        if params.timing is not None:  # the planner's own nominal timing (decoupled baseline)
            gait = replace(gait, swing_duration=params.timing[0],
                           stance_duration=params.timing[1])
        self.params = params
        self.gait, self.hm, self.cm, self.rng = gait, heightmap, costmap, rng
        self.free_T = params.free_durations if free_durations is None else free_durations
        self.free_df = free_footholds
        self.model = HorizonModel(robot, heightmap, gait, params.foothold_rule,
                                  params.lateral_from_path, params.stability_samples,
                                  params.bounds.foothold, params.energy_axes,
                                  SwingShape.from_config(
                                      controller,
                                      np.array([robot.knee_sign[leg] for leg in CCW]),
                                      robot.foot_radius),
                                  params.leg_clearance, controller.attitude_follow)
        self._previous: Problem | None = None
        self._previous_u: NDArray | None = None
        self._grid_cache: tuple[tuple[NDArray, ...], tuple[NDArray, ...]] | None = None

    def set_map(self, heightmap, costmap) -> None:
        """Plan on these maps from the next replan on (a rebuilt perceived map, errors.map)."""
        self.hm, self.cm = heightmap, costmap
        self.model.set_map(heightmap)

    @property
    def settings(self) -> CMASettings:
        """The CMA-ES settings of a replan (``planner.cma``)."""
        return self.params.cma

    @property
    def stability_margin(self) -> float:
        """[m] how far inside the support polygon the CoP is kept (``planner.stability_margin``)."""
        return self.params.stability_margin

    # ------------------------------------------------------------------ objective
    def terms(self, traj: Trajectory, pb: Problem) -> dict[str, NDArray]:
        """Every cost term (P,) of a rolled-out population (unweighted)."""
        (energy, cop_margin, pend_length, dcm_margin, reach, hfe_out, swing_hfe, swing_speed,
         clear, swing_clear, next_swing) = (
            _costed(a) for a in (traj.energy, traj.cop_margin, traj.pend_length,
                                 traj.dcm_margin, traj.reach, traj.hfe_excess, traj.swing_hfe,
                                 traj.swing_speed, traj.clearance, traj.swing_clearance,
                                 traj.next_swing))
        g, layout, state = self.gait, pb.layout, pb.state
        t_nom = np.cumsum(layout.nominal[layout.t_idx])
        v_des = rot2(state.yaw)[:, 0] * g.velocity
        fh = traj.footholds
        hole = costs.off_ground(self.hm, fh[..., 0], fh[..., 1])
        return {
            "step_duration": costs.step_duration(traj.t_end, t_nom),
            "step_length": costs.step_length(traj.travel, g.velocity * t_nom),
            "velocity": costs.velocity(traj.com_end[:, -1] - np.asarray(state.com, float),
                                       traj.t_end[:, -1], v_des),
            "energy": costs.com_energy(energy),
            "terrain": costs.terrain(self.cm.cost(fh[..., 0], fh[..., 1]), hole,
                                     self.params.terrain_threshold, self.params.terrain_gain),
            "holes": costs.holes(hole),
            "stability": costs.stability(cop_margin, self.params.stability_margin),
            "pendulum": costs.pendulum(pend_length, *self.params.pendulum_length),
            "capture": costs.capture(dcm_margin, self.params.stability_margin),
            "region": costs.region(traj.region),
            "reach": costs.reach(reach, self.model.leg_reach, hfe_out, swing_hfe),
            "swing_speed": costs.swing_speed(swing_speed, self.params.swing_speed_max),
            # not computed at weight 0 (the kernel skips it too: a third of its cost)
            "clearance": (costs.clearance(clear, swing_clear)
                          if self.params.weights.get("clearance", 0.0) else np.zeros(len(fh))),
            "next_swing": (costs.next_swing(next_swing)
                           if self.params.weights.get("next_swing", 0.0) else np.zeros(len(fh))),
        }

    def kernel_grids(self) -> tuple[NDArray, ...]:
        """The compiled objective's map grids (:func:`_readonly`): the height map, the swing
        foot's and the leg points' grounds, the cost map, and the leg points' ground's tiles
        (kernel.tile_max). Converted once per map, not once per
        replan: a cost map is float32 and a flat map a broadcast view, both copied (on the
        bench's 1 km endless map, 80 MB a replan). Cached while the planner's maps are the same
        read-only arrays (a writeable one is converted every time)."""
        src = (self.hm.z, self.model.foot_ground.z, self.model.leg_ground.z, self.cm.total)
        cached = self._grid_cache
        if cached is not None and all(a is b for a, b in zip(cached[0], src, strict=True)):
            return cached[1]
        from locoplan.planning import kernel

        grids = (*(_readonly(a) for a in src), kernel.tile_max(src[2]))
        if not any(a.flags.writeable for a in src):
            self._grid_cache = (src, grids)
        return grids

    def kernel_model(self, R: NDArray, lateral_ref: float) -> tuple[NDArray, NDArray, NDArray]:
        """The compiled kernel's (params, hips, grid) (kernel.KernelProblem's) for heading R
        (2, 2) and the commanded lateral line lateral_ref [m]: the model's scalars, the hips
        and the map's frame."""
        from locoplan.planning import kernel

        model, hm, g, p = self.model, self.hm, self.gait, self.params
        v_des = R[:, 0] * g.velocity
        params = np.zeros(kernel.N_PARAMS)
        params[:16] = [model.h_nom, g.velocity, v_des[0], v_des[1], p.terrain_threshold,
                       p.terrain_gain, p.stability_margin, *p.pendulum_length,
                       g.n_phases, lateral_ref, *model.half_region, *model.energy_axes,
                       p.swing_speed_max]
        params[16] = g.step_height
        params[17] = model.leg_reach
        params[18] = model.hfe_offset
        params[19], params[20] = model.thigh, model.shank
        params[21:25] = model.apex_s
        params[25] = model.foot_radius
        params[26], params[27] = model.radii["shank"], model.radii["thigh"]
        params[28] = model.leg_margin
        sw = model.swing
        params[29], params[30] = sw.clearance, sw.extra
        params[31] = len(sw.options)
        params[32:32 + len(sw.options)] = sw.options
        params[35] = model.follow
        params[36] = sw.noise_sigmas * hm.noise_std
        hole = np.nan if hm.hole_below is None else float(hm.hole_below)
        grid = np.array([hm.origin[0], hm.origin[1], hm.resolution, hm.x_max, hm.y_max, hole,
                         0.0])
        hips = np.ascontiguousarray(np.column_stack(
            [model.hips_rel, model.hfe_lo, model.hfe_hi, model.knee_sign]))
        return params, hips, grid

    def kernel_problem(self, pb: Problem) -> kernel.KernelProblem:
        """The compiled objective's view of pb (planning/kernel.py): the same model and terms."""
        from locoplan.planning import kernel

        layout, state, model = pb.layout, pb.state, self.model
        H = layout.horizon
        R = rot2(state.yaw)
        swing = np.array([-1 if leg is None else CCW.index(leg) for leg in layout.swing_leg])
        support = np.full((H, 4), -1)
        for j, leg in enumerate(layout.swing_leg):
            sup = model.support[leg]
            support[j, :len(sup)] = sup
        nan2 = np.full((H, 2), np.nan)
        params, hips, grid = self.kernel_model(R, state.lateral_ref)
        i64 = np.int64
        z, zfoot, zleg, cost, tiles = self.kernel_grids()
        return kernel.KernelProblem(
            t_idx=layout.t_idx.astype(i64), dp_idx=layout.dp_idx.astype(i64),
            df_idx=np.maximum(layout.df_idx, 0).astype(i64),
            cop0_idx=(layout.cop0_idx if layout.cop0_idx is not None
                      else np.array([-1, -1])).astype(i64),
            swing=swing.astype(i64), edges=model.phase_edges(layout).astype(i64),
            support=support.astype(i64),
            t_nom=np.cumsum(layout.nominal[layout.t_idx]),
            com=np.asarray(state.com, float), vel=np.asarray(state.com_vel, float),
            cop=np.asarray(state.cop, float),
            feet=np.array([state.feet[leg] for leg in CCW], float), R=np.ascontiguousarray(R),
            offsets=np.array([model.offsets[leg] for leg in CCW], float),
            xi_ref=nan2 if pb.xi_ref is None else np.ascontiguousarray(pb.xi_ref, float),
            fixed=nan2 if pb.fixed_footholds is None else np.ascontiguousarray(
                pb.fixed_footholds, float),
            anchors=nan2 if pb.anchors is None else np.ascontiguousarray(pb.anchors, float),
            samples=model.s.astype(float), z=z, zfoot=zfoot, zleg=zleg, zleg_tiles=tiles,
            cost=cost,
            grid=grid, hips=hips, params=params,
            weights=np.array([self.params.weights.get(k, 0.0) for k in kernel.TERMS]),
            flags=np.array([pb.xi_ref is not None, pb.fixed_footholds is not None,
                            pb.anchors is not None, model.rule_code, model.lateral_from_path],
                           dtype=i64),
        )

    def simulate(self, u: NDArray, pb: Problem, costs: bool = True) -> Trajectory:
        """S(U) of parameter vectors u (P, n); costs=False: the motion only (see
        :meth:`HorizonModel.simulate`)."""
        return self.model.simulate(u, pb.layout, pb.state, pb.fixed_footholds, pb.xi_ref,
                                   pb.anchors, costs=costs)

    def evaluate(self, u: NDArray, pb: Problem, excess: NDArray | None = None
                 ) -> tuple[NDArray, dict[str, NDArray]]:
        """Weighted total cost (P,) of parameter vectors u (P, n) and the unweighted terms."""
        t = self.terms(self.simulate(u, pb), pb)
        if excess is not None:
            t["box"] = costs.box(excess)
        total = cast(NDArray, sum(self.params.weights.get(k, 0.0) * val for k, val in t.items()))
        return total, t

    # ------------------------------------------------------------------ initial guess
    def nominal_feet(self, layout: Layout, state: PlanState, df: NDArray | None = None
                     ) -> list[dict[str, NDArray]]:
        """Feet at each phase start (and after the last) along the straight nominal CoM path,
        each foothold shifted by df (H, 2) [m] (horizontal frame) if given."""
        g, R = self.gait, rot2(state.yaw)
        feet = {leg: np.asarray(state.feet[leg], float) for leg in CCW}
        seq = [dict(feet)]
        lead = 0.0
        if self.model.neutral:  # the foothold rule at the commanded speed and nominal timing
            lead = float(neutral_lead(np.asarray(g.velocity), np.asarray(
                (g.cycle_duration - g.swing_duration) * layout.cadence)))
        coms = self.nominal_coms(layout, state)
        for j, leg in enumerate(layout.swing_leg):
            if leg is not None:
                off = self.model.offsets[leg] + [lead, 0.0] + (0.0 if df is None else df[j])
                xy = coms[j] + R @ off
                feet[leg] = np.array([xy[0], xy[1], float(self.hm.height(xy[0], xy[1]))])
            seq.append(dict(feet))
        return seq

    def nominal_coms(self, layout: Layout, state: PlanState) -> NDArray:
        """(H, 2) [m]: the CoM at each phase end on the straight nominal path (the commanded
        velocity along the heading from the state's CoM, on the commanded lateral line)."""
        g, R = self.gait, rot2(state.yaw)
        lateral = R[:, 1]
        coms, t = np.empty((layout.horizon, 2)), 0.0
        for j in range(layout.horizon):
            t += layout.nominal[layout.t_idx[j]]
            com = np.asarray(state.com, float) + R[:, 0] * g.velocity * t
            coms[j] = com - lateral * ((com - [0.0, state.lateral_ref]) @ lateral)
        return coms

    def foothold_guess(self, layout: Layout, state: PlanState) -> NDArray:
        """df (H, 2) [m]: per swing, the best cell of the foothold region around the nominal
        foothold on the cost map (zero for stance phases), the cells scored also by the
        kinematic terms the cost map cannot see, in the terrain term's units: the leg's dip
        into the terrain there and its next swing (horizon.HorizonModel.foothold_checks; a
        CMA-ES step of ~2 cm cannot carry a foothold from just before a riser onto its step),
        along the straight nominal CoM path."""
        seq = self.nominal_feet(layout, state)
        sw = [j for j, leg in enumerate(layout.swing_leg) if leg is not None]
        df = np.zeros((layout.horizon, 2))
        w_terrain = self.params.weights.get("terrain", 0.0)
        if not sw or w_terrain <= 0:
            return df
        nom = np.array([seq[j + 1][leg][:2] for j, leg in enumerate(layout.swing_leg)
                        if leg is not None])  # the swings sw, in order
        R = rot2(state.yaw)
        feet = np.array([[seq[j][lg] for lg in CCW] for j in range(layout.horizon)])
        p = self.params
        off = costs.best_offsets(self.cm, self.hm, nom, p.bounds.foothold, p.foothold_search_step,
                                 p.terrain_threshold, p.terrain_gain,
                                 extra=self._kinematic_score(layout, sw,
                                                             self.nominal_coms(layout, state),
                                                             feet, layout.nominal[layout.t_idx],
                                                             R))
        df[sw] = off @ rot2(state.yaw)  # world -> horizontal frame
        return df

    def _kinematic_score(self, layout: Layout, sw: list[int], coms: NDArray, feet: NDArray,
                         T: NDArray, R: NDArray):
        """The foothold searches' extra score (costs.best_offsets ``extra``), or None: the
        swing leg of phase sw[k] landing on each cell with the CoM at coms[sw[k]] (2,), the other
        feet as in feet[sw[k]] (4, 3) (CCW), phase durations T (H,): its dip into the terrain
        there and its next swing (horizon.HorizonModel.foothold_checks), weighted as the
        'clearance' and 'next_swing' terms, in the terrain term's units. A CMA-ES step of ~2 cm
        cannot carry a foothold from just before a riser onto its step: the search must."""
        w_terrain = self.params.weights.get("terrain", 0.0)
        if w_terrain <= 0:
            return None
        w_dip = self.params.weights.get("clearance", 0.0) / w_terrain
        w_next = self.params.weights.get("next_swing", 0.0) / w_terrain
        if w_dip <= 0 and w_next <= 0:
            return None
        mean_cycle = float(np.mean(T)) * self.gait.n_phases
        from locoplan.planning import kernel

        # compiled (kernel.foothold_checks, HorizonModel.foothold_checks's arithmetic): in
        # numpy these checks were about half of a replan's time
        grids = self.kernel_grids()
        params, hips, grid = self.kernel_model(R, 0.0)
        lims = kernel.range_sectors(hips)

        def score(k: int, X: NDArray, Y: NDArray) -> NDArray:
            j = sw[k]
            cells = np.column_stack([X, Y, self.hm.height(X, Y)])
            dip, nxt = kernel.foothold_checks(CCW.index(layout.swing_leg[j]), cells, coms[j],
                                              feet[j], float(T[j]), mean_cycle - float(T[j]),
                                              R, grids, grid, hips, lims, params)
            return w_dip * dip + w_next * nxt
        return score

    def reference(self, layout: Layout, state: PlanState,
                  feet_seq: list[dict[str, NDArray]] | None = None) -> tuple[NDArray, NDArray]:
        """Nominal durations, no foothold shift, and CoP shifts from the divergent component of
        motion (DCM, xi = x + x'/w).

        Each phase's CoP ends near a waypoint, the centre of the (shrunk) intersection of its
        support polygon with the next one's; the waypoints are moved as little as possible
        (least squares) so that the DCM ends the horizon ahead of the last CoP by v_cmd / w, as
        in steady walking. The DCM obeys xi_j = E_j xi_{j-1} + al_j p_j + ga_j p_{j-1} for a
        linear CoP, so xi_H is linear in the CoP waypoints and the correction is closed-form.
        With a free initial CoP (first plan, robot at rest) the start CoP is a waypoint too.
        Returns u (n,) (CoP entries: the shifts dp) and the DCM at each phase end (H, 2) [m].
        """
        seq = feet_seq or self.nominal_feet(layout, state)
        u = layout.nominal.copy()
        H = layout.horizon
        w = float(np.sqrt(cart_table.GRAVITY / self.model.h_nom))
        T = u[layout.t_idx]
        E = np.exp(w * T)
        k = 1.0 / (w * T)
        al, ga = 1 + k - k * E, k * E - k - E
        fwd = rot2(state.yaw)[:, 0] * self.gait.velocity
        way = []
        for j, leg in enumerate(layout.swing_leg):
            a = np.array([f for lg, f in seq[j].items() if lg != leg])[:, :2]
            nxt = self.gait.swing_leg(layout.phase_index[j] + 1)
            b = np.array([f for lg, f in seq[j + 1].items() if lg != nxt])[:, :2]
            way.append(support.safe_centroid(a, b, self.params.stability_margin))
        p_state = np.asarray(state.cop, float)
        free0 = layout.cop0_idx is not None
        if free0:
            cur = np.array([f for lg, f in seq[0].items() if lg != layout.swing_leg[0]])[:, :2]
            way0 = support.centroid(support.ccw(cur))
        else:
            way0 = p_state
        W = np.array([way0, *way])  # (H + 1, 2): CoP at the start and at each phase end
        # xi_H = prod(E) xi_0 + sum_j c_j p_j  (p_0 .. p_H)
        c = np.zeros(H + 1)
        for j in range(H):
            c *= E[j]
            c[j] += ga[j]
            c[j + 1] += al[j]
        g = c.copy()
        g[-1] -= 1.0
        if not free0:
            g[0] = 0.0
        xi0 = np.asarray(state.com, float) + np.asarray(state.com_vel, float) / w
        rhs = fwd / w - np.prod(E) * xi0 - (c[0] * p_state if not free0 else 0.0)
        lhs = g @ W
        P = W + np.outer(g, rhs - lhs) / (g @ g)
        if free0:
            u[layout.cop0_idx] = np.clip(P[0] - p_state, layout.lo[layout.cop0_idx],
                                         layout.hi[layout.cop0_idx])
            P[0] = p_state + u[layout.cop0_idx]
        xi, xi_ref = xi0, np.empty((H, 2))
        for j in range(H):
            u[layout.dp_idx[j]] = P[j + 1] - P[j]
            xi = xi_ref[j] = E[j] * xi + al[j] * P[j + 1] + ga[j] * P[j]
        return u, xi_ref

    # ------------------------------------------------------------------ planning
    @property
    def planned(self) -> bool:
        """Whether this planner has planned (``plan``) before: a later plan is not the
        trial's first, whose robot stands and whose start CoP may be free."""
        return self._previous is not None

    def layout(self, state: PlanState, first: bool | None = None,
               cadence: float = 1.0) -> Layout:
        """The horizon's variables from this state, the nominal durations the gait's times
        ``cadence``. The initial CoP is free (``planner.free_start_cop``) at the first plan
        only: ``first``, or (None) when this planner has not planned yet (:attr:`planned`)."""
        if first is None:
            first = not self.planned
        return make_layout(self.gait, state.phase, self.params.horizon, self.params.bounds,
                           free_T=self.free_T, free_df=self.free_df,
                           free_cop0=self.params.free_start_cop and first, cadence=cadence)

    def problem(self, state: PlanState, feet_seq=None, fixed_footholds=None, *,
                first: bool | None = None) -> Problem:
        """The replan's Problem; its u0 is the initial guess (reference: zero DCM offsets).
        ``first``: see :meth:`layout` (the bench plans mid-course states with first=False).

        With several ``planner.cadence`` scales, one guess per scale of the nominal durations
        (its footholds searched twice, its CoP steered, its step terms' nominal timing scaled
        with it), and the one the objective scores lowest: the cadence is the objective's
        choice, CMA-ES then moves each duration from there. (Choosing before the second
        foothold search, :meth:`refine_footholds`, halves the guess's cost, but crossed the 40
        cm gap in 7 of 20 seeds instead of 14 and the 14 cm stairs in 12 instead of 18.)"""
        searched = feet_seq is None and self.free_df  # the footholds are the guess's own
        refine = searched and self.params.cop_variables == "dcm"

        def guess(cadence: float) -> Problem:
            pb = self._problem(state, feet_seq, fixed_footholds, first, cadence)
            return self.refine_footholds(pb) if refine else pb

        scales = self.params.cadence
        if len(scales) == 1:
            return guess(scales[0])
        from locoplan.planning import kernel

        def cost(pb: Problem) -> float:
            return float(kernel.objective(pb.u0[None, :], np.zeros(1),
                                          self.kernel_problem(pb))[0][0])
        return min((guess(c) for c in scales), key=cost)  # the first of equals, as before

    def _problem(self, state: PlanState, feet_seq, fixed_footholds, first: bool | None,
                 cadence: float) -> Problem:
        """The guess at one cadence, before :meth:`refine_footholds`."""
        layout = self.layout(state, first, cadence)
        df = None
        if feet_seq is None and self.free_df:
            df = self.foothold_guess(layout, state)
            feet_seq = self.nominal_feet(layout, state, df)
        u0, xi_ref = self.reference(layout, state, feet_seq)
        if df is not None:
            sw = layout.df_idx[:, 0] >= 0
            u0[layout.df_idx[sw]] = df[sw]
        if self.params.cop_variables == "dcm":
            u0[layout.dp_idx] = 0.0
            return Problem(layout, state, u0, xi_ref, fixed_footholds)
        u0[layout.dp_idx] = np.clip(u0[layout.dp_idx], layout.lo[layout.dp_idx],
                                    layout.hi[layout.dp_idx])
        return Problem(layout, state, u0, None, fixed_footholds)

    def refine_footholds(self, pb: Problem) -> Problem:
        """Search the foothold regions again around the footholds the initial guess really
        produces. The first search centred them on a straight nominal CoM path; the rolled-out
        CoM (sway, timing) ends elsewhere, and since a foothold is the CoM at the phase end plus
        an offset, a cell chosen a few centimetres from an edge could land beyond it."""
        layout = pb.layout
        sw = np.flatnonzero(layout.df_idx[:, 0] >= 0)
        if len(sw) == 0:
            return pb
        traj = self.simulate(pb.u0[None, :], pb, costs=False)
        fh = traj.footholds[0, :, :2]  # (S, 2) world
        R = rot2(pb.state.yaw)
        rule = fh - pb.u0[layout.df_idx[sw]] @ R.T  # the guess's foothold rule points
        p = self.params
        extra = self._kinematic_score(layout, list(sw), traj.com_end[0], traj.feet[0],
                                      traj.T[0], R)
        off = costs.best_offsets(self.cm, self.hm, rule, p.bounds.foothold,
                                 p.foothold_search_step, p.terrain_threshold, p.terrain_gain,
                                 extra=extra)
        if p.hole_region is not None:
            off, layout = self._search_past_holes(layout, sw, rule, off, extra)
        u0 = pb.u0.copy()
        u0[layout.df_idx[sw]] = off @ R
        anchors = None
        if self.params.foothold_frame == "reference":
            anchors = np.full((layout.horizon, 2), np.nan)
            anchors[sw] = rule
        return replace(pb, layout=layout, u0=u0, anchors=anchors)

    def _search_past_holes(self, layout: Layout, sw: NDArray, rule: NDArray, off: NDArray,
                           extra) -> tuple[NDArray, Layout]:
        """planner.hole_region: a swing whose foothold region holds no solid cell (the search's
        best is a hole: a gap's middle) is searched again in the larger hole_region around the
        same rule point, and its foothold box, the CMA-ES bounds of its shift, widened to it.
        The ``region`` term still measures the shift against the foothold region: a landing
        past a gap costs its excess softly, a foot in the gap costs ``holes``. Swings with a
        solid cell keep their search and box, so a terrain without holes plans as without it."""
        p = self.params
        assert p.hole_region is not None
        cells = rule + off
        empty = np.flatnonzero(costs.off_ground(self.hm, cells[:, 0], cells[:, 1]))
        if empty.size == 0:
            return off, layout
        sub = None if extra is None else (lambda k, X, Y: extra(int(empty[k]), X, Y))
        off = off.copy()
        off[empty] = costs.best_offsets(self.cm, self.hm, rule[empty], p.hole_region,
                                        p.foothold_search_step, p.terrain_threshold,
                                        p.terrain_gain, extra=sub)
        lo, hi = layout.lo.copy(), layout.hi.copy()
        half = np.asarray(p.hole_region, float) / 2
        for k in empty:
            idx = layout.df_idx[sw[k]]
            lo[idx] = np.minimum(lo[idx], -half)
            hi[idx] = np.maximum(hi[idx], half)
        return off, replace(layout, lo=lo, hi=hi)

    def warm_guess(self, pb: Problem) -> Problem:
        """The previous solution shifted by one phase (its first phase was executed)."""
        prev, u_prev, layout = self._previous, self._previous_u, pb.layout
        if prev is None or u_prev is None:  # set together, by plan()
            return pb
        if prev.layout.phase_index[1:] != layout.phase_index[:-1]:
            return pb
        pl = prev.layout
        u = pb.u0.copy()
        for j in range(layout.horizon - 1):
            u[layout.t_idx[j]] = u_prev[pl.t_idx[j + 1]]
            u[layout.dp_idx[j]] = u_prev[pl.dp_idx[j + 1]]
            if layout.df_idx[j, 0] >= 0:
                u[layout.df_idx[j]] = u_prev[pl.df_idx[j + 1]]
        xi, ref, prev_ref = pb.xi_ref, pb.xi_ref, prev.xi_ref
        if ref is not None and prev_ref is not None:
            xi = ref.copy()
            xi[:-1] = prev_ref[1:] + u_prev[pl.dp_idx[1:]]  # the previous plan's DCM ends
            xi[-1] = xi[-2] + ref[-1] - ref[-2]  # appended phase: fresh step
            u[layout.dp_idx[:-1]] = 0.0
        return replace(pb, u0=u, xi_ref=xi)

    def stds(self, layout: Layout) -> NDArray:
        """Per-variable multipliers of sigma0 (n_free,): the groups differ in sensitivity by
        orders of magnitude (a CoP centimetre matters more than a foothold centimetre)."""
        s = np.full(layout.n, self.params.sigma_groups["foothold"])
        s[layout.t_idx] = self.params.sigma_groups["duration"]
        s[layout.dp_idx] = self.params.sigma_groups["cop"]
        if layout.cop0_idx is not None:
            s[layout.cop0_idx] = self.params.sigma_groups["cop"]
        return s[layout.free]

    def optimize(self, pb: Problem):
        """CMA-ES from pb.u0; returns (best u (n,), optimizer Result)."""
        from locoplan.planning import kernel

        kp = self.kernel_problem(pb)

        def objective(z: NDArray) -> NDArray:
            u, excess = pb.layout.unscale(z, pb.u0)
            return kernel.objective(u, excess, kp)[0]

        seed = int(self.rng.integers(2**31 - 1))
        res = minimize(objective, pb.layout.scale(pb.u0), self.params.cma, seed,
                       self.stds(pb.layout))
        u, _ = pb.layout.unscale(res.z[None, :], pb.u0)
        return u[0], res

    def plan(self, state: PlanState) -> PhasePlan:
        """Optimize the horizon from ``state``; phases[0] is the one to execute."""
        t0 = time.perf_counter()
        pb = self.problem(state)
        if self.params.warm_start:
            pb = self.warm_guess(pb)
        u, res = self.optimize(pb)
        self._previous, self._previous_u = pb, u
        ms = (time.perf_counter() - t0) * 1e3
        return self.to_plan(u, pb, ms, res)

    def to_plan(self, u: NDArray, pb: Problem, ms: float, res) -> PhasePlan:
        """The PhasePlan of one parameter vector u (n,)."""
        # one rollout of u (row 0) and of the initial guess (row 1, for what CMA-ES changed);
        # the cost terms of u from the compiled objective (== the numpy terms to 1e-9,
        # tests/test_kernel.py), without its box term: u is inside its box
        from locoplan.planning import kernel

        traj = self.simulate(np.stack([u, pb.u0]), pb, costs=False)
        _, out = kernel.objective(u[None, :], np.zeros(1), self.kernel_problem(pb))
        terms = {k: out[:, i] for i, k in enumerate(kernel.TERMS) if k != "box"}
        w = self.params.weights
        total = cast(NDArray, sum(w.get(k, 0.0) * val for k, val in terms.items()))
        layout, state = pb.layout, pb.state
        phases, t, s = [], float(state.t), 0
        for j, leg in enumerate(layout.swing_leg):
            feet = {lg: traj.feet[0, j, i].copy() for i, lg in enumerate(CCW)}
            fh = None
            if leg is not None:
                fh = traj.footholds[0, s].copy()
                s += 1
            phases.append(Phase(
                index=layout.phase_index[j], swing_leg=leg, t_start=t,
                duration=float(traj.T[0, j]), com0=traj.com0[0, j].copy(),
                vel0=traj.vel0[0, j].copy(), cop0=traj.cop0[0, j].copy(),
                cop_shift=traj.dp[0, j].copy(), height=float(traj.height[0, j]), foothold=fh,
                stance={lg: f for lg, f in feet.items() if lg != leg},
            ))
            t += float(traj.T[0, j])
        moved = np.linalg.norm(traj.footholds[0, :, :2] - traj.footholds[1, :, :2], axis=1)
        info = {"evaluations": res.evaluations, "iterations": res.iterations,
                "history": res.history, "terms": {k: float(v[0]) for k, v in terms.items()},
                # what CMA-ES changed against its initial guess (the ablation's evidence)
                "guess_cost": float(res.history[0][1]) if res.history else float("nan"),
                "foothold_moved_m": float(np.median(moved)) if len(moved) else 0.0,
                "duration_moved_s": float(np.abs(traj.T[0] - traj.T[1]).mean()),
                "cadence": pb.layout.cadence}
        return PhasePlan(phases=tuple(phases), planning_ms=ms, cost=float(total[0]), info=info)
