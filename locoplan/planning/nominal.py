"""The nominal planner: no optimization, the "no optimization" baseline.

Nominal phase durations from the gait; the CoP of each phase is steered, in closed form, so that
the divergent component of motion (DCM, xi = x + xdot / w) ends the phase ahead of a safe point
of the next support polygon by the commanded velocity; the CoP end is then kept inside the
intersection of this phase's and the next phase's support polygons, shrunk by the stability
margin. Footholds: the CoM at the end of the swing plus the nominal foot offset plus half the
stance travel (so the leg sweeps symmetrically about its hip).
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from typing import Any

import numpy as np
import piqp
from numpy.typing import NDArray

from locoplan.planning import cart_table, support
from locoplan.planning.gait import Gait
from locoplan.planning.horizon import rot2
from locoplan.planning.plan import Phase, PhasePlan, PlanState


def _xy(feet: dict[str, NDArray]) -> NDArray:
    return np.array([f[:2] for f in feet.values()])


@dataclass(frozen=True)
class NominalParams:
    """The nominal planner's numbers (configs/planner/nominal.yaml), built and checked at the
    edge (:meth:`from_config`)."""

    horizon: int  # phases planned ahead
    stability_margin: float  # [m] the CoP keeps this far inside the support polygon
    cop_weight: float  # "CoP near the safe point" against "DCM on target" (our choice: 0.3)

    KEYS = ("name", "horizon", "stability_margin", "cop_weight")
    """The keys of configs/planner/nominal.yaml: each must be given, no other is known."""

    @classmethod
    def from_config(cls, pc: Any) -> NominalParams:
        """From a ``planner`` block; a one-line ConfigError naming the key for a value no plan
        can be made with, a missing key or one the block does not have."""
        from locoplan.planning.params import PlannerKeys

        k = PlannerKeys(pc)
        k.known("", cls.KEYS)
        return cls(k.whole("horizon", 1, " of phases"), k.non_negative("stability_margin", " [m]"),
                   k.non_negative("cop_weight"))


class NominalPlanner:
    """Fixed timing, DCM-steered CoP, nominal footholds."""

    def __init__(self, params: NominalParams, robot, heightmap, costmap, gait: Gait,
                 rng: np.random.Generator):
        self.gait = gait
        self.robot = robot
        self.hm = heightmap
        self.params = params
        self.offsets = {leg: np.asarray(f[:2]) for leg, f in robot.nominal_feet.items()}
        self.h = robot.com_height
        self.cop_weight = params.cop_weight

    @property
    def stability_margin(self) -> float:
        """[m] how far inside the support polygon the CoP is kept (``planner.stability_margin``)."""
        return self.params.stability_margin

    def set_map(self, heightmap, costmap) -> None:
        """Plan on these maps from the next replan on (a rebuilt perceived map, errors.map)."""
        self.hm = heightmap

    def foothold(self, leg: str, com_end: NDArray, state: PlanState) -> NDArray:
        g = self.gait
        bias = g.velocity * (g.cycle_duration - g.swing_duration) / 2
        R = rot2(state.yaw)
        xy = com_end + R @ (self.offsets[leg] + np.array([bias, 0.0]))
        # Lateral placement relative to the commanded path, not to the swaying CoM.
        n = R @ np.array([0.0, 1.0])
        xy = xy - n * (n @ (com_end - np.array([0.0, state.lateral_ref])))
        z = float(self.hm.height(np.array(xy[0]), np.array(xy[1])))
        return np.array([xy[0], xy[1], z])

    def _cop_points(self, M, m, xi_star, safe, polys) -> NDArray:
        """CoP end points u (N, 2): min |M u + m - xi*|^2 + w |u - safe|^2, u_i in polys[i].

        A small QP (piqp); x and y are coupled only through the polygon constraints.
        """
        N = len(safe)
        wp = self.cop_weight
        Mx = np.kron(M, np.eye(2))  # variables ordered u0x, u0y, u1x, ...
        P = 2 * (Mx.T @ Mx + wp * np.eye(2 * N))
        q = -2 * (Mx.T @ (xi_star - m).ravel() + wp * safe.ravel())
        rows, hu = [], []
        for i, poly in enumerate(polys):
            for a, b, c in support.edge_lines(poly):
                r = np.zeros(2 * N)
                r[2 * i:2 * i + 2] = [-a, -b]  # a x + b y + c >= 0  <=>  -a x - b y <= c
                rows.append(r)
                hu.append(c)
        G = np.array(rows)
        solver = piqp.DenseSolver()
        solver.settings.verbose = False
        solver.setup(np.asfortranarray(P), q, None, None, np.asfortranarray(G),
                     np.full(len(hu), -np.inf), np.array(hu), None, None)
        if solver.solve() != piqp.PIQP_SOLVED:
            return safe.copy()
        return np.array(solver.result.x).reshape(N, 2)

    def plan(self, state: PlanState) -> PhasePlan:
        t0 = time.perf_counter()
        g = self.gait
        w = float(cart_table.omega(self.h))
        fwd = rot2(state.yaw) @ np.array([g.velocity, 0.0])
        # Pass 1: timing, footholds (along the commanded path) and each phase's safe polygon.
        feet = {k: np.asarray(v, dtype=float) for k, v in state.feet.items()}
        legs, durations, stances, footholds, polys = [], [], [], [], []
        x_ref = state.com.copy()
        for i in range(self.params.horizon):
            k = state.phase + i
            leg, dur = g.swing_leg(k), g.nominal_duration(k)
            x_ref = x_ref + fwd * dur
            stance = {lg: f for lg, f in feet.items() if lg != leg}
            foothold: NDArray | None = None
            after = dict(feet)
            if leg:
                foothold = self.foothold(leg, x_ref, state)
                after[leg] = foothold
            nxt = {lg: f for lg, f in after.items() if lg != g.swing_leg(k + 1)}
            legs.append(leg)
            durations.append(dur)
            stances.append(stance)
            footholds.append(foothold)
            polys.append(support.safe_polygon(_xy(stance), _xy(nxt), self.params.stability_margin))
            feet = after
        # Pass 2 (backward): DCM targets at the phase ends for CoPs resting at the safe points.
        N = self.params.horizon
        safe = np.array([support.centroid(p) for p in polys])
        T = np.array(durations)
        xi_star = np.zeros((N, 2))
        xi = safe[-1] + fwd / w
        for i in range(N - 1, -1, -1):
            xi_star[i] = xi
            xi = safe[i] + np.exp(-w * T[i]) * (xi - safe[i])
        # Pass 3: CoP end points u_i by linear least squares: reach the DCM targets while
        # keeping the CoP near the safe points; xi_end = M u + m is affine in u.
        first = support.shrink_or_self(np.array(list(stances[0].values())),
                                       self.params.stability_margin)
        p0 = support.project_inside(first, state.cop)
        e = np.exp(w * T)
        c = (e - 1 - w * T) / (w * T)
        M = np.zeros((N, N))
        m = np.zeros((N, 2))
        row, off = np.zeros(N), state.com + state.com_vel / w  # xi_start = row @ u + off
        for i in range(N):
            # xi_end = e xi_start - (e - 1) p_start - c (u_i - p_start)
            prow, poff = (np.zeros(N), p0) if i == 0 else (np.eye(N)[i - 1], np.zeros(2))
            row = e[i] * row + (c[i] - (e[i] - 1)) * prow
            off = e[i] * off + (c[i] - (e[i] - 1)) * poff
            row[i] -= c[i]
            M[i], m[i] = row, off
        u = self._cop_points(M, m, xi_star, safe, polys)
        x, v, p, t = state.com.copy(), state.com_vel.copy(), p0, state.t
        phases = []
        for i in range(N):
            dp = u[i] - p
            phases.append(
                Phase(
                    index=state.phase + i, swing_leg=legs[i], t_start=t, duration=T[i],
                    com0=x, vel0=v, cop0=p, cop_shift=dp, height=self.h,
                    foothold=footholds[i], stance=stances[i],
                )
            )
            x, v = cart_table.end_state(x, v, p, dp, T[i], w)
            p, t = u[i], t + T[i]
        ms = (time.perf_counter() - t0) * 1e3
        return PhasePlan(phases=tuple(phases), planning_ms=ms)
