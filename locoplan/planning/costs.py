"""Cost terms and soft constraints of the coupled planner (paper.md section 4), one per function.

Every term takes arrays of a whole CMA-ES population (P candidates, H phases; see
:class:`~locoplan.planning.horizon.Trajectory`) and returns a (P,) array; the planner sums them
with the weights of ``configs/planner/<name>.yaml``. Soft constraints return the summed violation
(the authors penalized weight * |violation|, weight 10 000).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

TERMS = ("step_duration", "step_length", "velocity", "energy", "terrain", "holes", "stability",
         "pendulum", "capture", "region", "reach", "swing_speed", "box", "clearance", "next_swing")
"""The terms a planner's ``weights`` may name, in the order of the compiled objective's
(planning/kernel.py) output columns. Defined here, not in the kernel, so that checking a config
(the sweep's parent validates every grid point) does not import numba (0.3-0.5 s)."""


def step_duration(t_end: NDArray, t_nominal: NDArray) -> NDArray:
    """Seed eq. 4: (sum_i (t_i - t_i^nom))^2 [s^2].

    t_end (P, H): time [s] elapsed from the plan start to the end of each phase; t_nominal (H,):
    the same at nominal timing (i * T_step for a uniform schedule).
    """
    return (t_end - t_nominal).sum(axis=1) ** 2


def step_length(travel: NDArray, d_nominal: NDArray) -> NDArray:
    """Seed eq. 4: (sum_i (d_i - d_i^nom))^2 [m^2].

    travel (P, H): CoM displacement [m] along the commanded direction at each phase end;
    d_nominal (H,): the commanded velocity times the nominal elapsed time (i * d_step).
    """
    return (travel - d_nominal).sum(axis=1) ** 2


def velocity(displacement: NDArray, duration: NDArray, v_des: NDArray) -> NDArray:
    """T-RO's velocity tracking |v_des - (x_N - x_0) / sum T|^2 [m^2/s^2].

    displacement (P, 2) [m]: CoM at the horizon end minus the start; duration (P,) [s];
    v_des (2,) [m/s].
    """
    v = displacement / duration[:, None]
    return ((v - v_des) ** 2).sum(axis=1)


def com_energy(energy: NDArray) -> NDArray:
    """Seed eq. 5: sum over phases of the closed-form integral of |x''|^2 [m^2/s^3].

    energy (P, H): per-phase integrals from cart_table.energy.
    """
    return energy.sum(axis=1)


def terrain(cost: NDArray, hole: NDArray, threshold: float = 0.8, gain: float = 1.0) -> NDArray:
    """Seed eq. 5: the cost map at every planned foothold, plus the authors' quadratic penalty.

    cost (P, S): cost map T in [0, 1] at the S footholds of the horizon; hole (P, S) bool: the
    foothold is in a hole or off the map (costs 1). Returns sum_s T_s + gain * ((T_s - threshold)
    / (1 - threshold))^2 where T_s > threshold (dimensionless).
    """
    return terrain_each(cost, hole, threshold, gain).sum(axis=1)


def terrain_each(cost: NDArray, hole: NDArray, threshold: float = 0.8, gain: float = 1.0
                 ) -> NDArray:
    """The terrain term of each foothold, same shape as cost (see :func:`terrain`)."""
    T = np.where(hole, 1.0, cost)
    over = np.maximum(T - threshold, 0.0) / max(1.0 - threshold, 1e-9)
    return T + gain * over**2


def holes(hole: NDArray) -> NDArray:
    """Soft constraint (ours): the number of planned footholds (P, S) in a hole or off the map.

    The cost map alone ranks a hole (T = 1) barely worse than the rim of an edge (T near 1); a
    foothold in a hole ends the trial, so it gets its own, constraint-sized weight.
    """
    return hole.sum(axis=1).astype(float)


def stability(cop_margin: NDArray, margin: float) -> NDArray:
    """Seed eq. 6, soft: summed violation [m] of 'the CoP is r inside the support polygon'.

    cop_margin (P, H, K) [m]: signed distance of the CoP to each phase's support polygon at K
    points along the phase (positive inside). The CoP moves linearly, so the two phase ends
    decide whether the whole segment lies in the (convex) shrunk polygon; interior samples only
    grade how far outside it runs.
    """
    return np.maximum(margin - cop_margin, 0.0).reshape(len(cop_margin), -1).sum(axis=1)


def pendulum(length: NDArray, h_min: float, h_max: float) -> NDArray:
    """Seed eq. 6, soft: summed violation [m] of h_min <= |x - p| <= h_max.

    length (P, H, 2) [m]: CoM-to-CoP distance (3-D, CoM height above the support plane) at the
    start and end of each phase.
    """
    v = np.maximum(length - h_max, 0.0) + np.maximum(h_min - length, 0.0)
    return v.reshape(len(length), -1).sum(axis=1)


def capture(dcm_margin: NDArray, margin: float) -> NDArray:
    """Soft terminal condition (ours): violation [m] of 'the divergent component of motion
    xi = x + x'/w at the horizon end lies r inside the final support polygon'.

    dcm_margin (P,) [m]: signed distance of xi to that polygon. Keeps the horizon from ending
    with a CoM that the next horizon cannot catch.
    """
    return np.maximum(margin - dcm_margin, 0.0)


def region(excess: NDArray) -> NDArray:
    """Soft constraint (ours): summed distance [m] (P, S) -> (P,) of the footholds outside the
    foothold region around the foothold rule point of the CoM each candidate plans: the leg's
    reach, and the convex support polygon the region keeps (paper.md section 3)."""
    return excess.sum(axis=1)


def reach(distance: NDArray, reach_max: float, hfe_excess: NDArray,
          swing_hfe: NDArray) -> NDArray:
    """Soft constraint (ours): how far [m] the feet on the ground, at both ends of each phase,
    lie outside their legs' workspace, summed (P, H, 2, 4) -> (P,): the hip-to-foot distances
    over the leg's reach (a leg stretched further hits its knee stop), plus the HFE angles
    outside their ranges as the knee's arc (a foot far ahead of a compressed hind leg, or
    behind a front one, turns the HFE into its stop), plus each swing leg's deepest HFE excess
    along its swing path (P, S)."""
    P = len(distance)
    return (np.maximum(distance - reach_max, 0.0).reshape(P, -1).sum(axis=1)
            + hfe_excess.reshape(P, -1).sum(axis=1) + swing_hfe.sum(axis=1))


def clearance(stance: NDArray, swing: NDArray) -> NDArray:
    """Soft constraint (ours): how deep [m] the legs dip into the terrain, summed (P,): the
    legs on the ground at both ends of each phase (P, H, 2, 4) and each swing leg's deepest dip
    along its path (P, S) (horizon.leg_clearance: shank, knee and thigh, not only the foot)."""
    return stance.reshape(len(stance), -1).sum(axis=1) + swing.sum(axis=1)


def next_swing(excess: NDArray) -> NDArray:
    """Soft constraint (ours): summed (P, S) -> (P,) deepest HFE excess plus deepest leg dip
    [m] of each planned foothold's next swing, one stride on at the commanded speed (horizon:
    a foothold the leg could not lift out of, e.g. a front foot just before a riser, with its
    HFE at the stop)."""
    return excess.sum(axis=1)


def swing_speed(speed: NDArray, v_max: float) -> NDArray:
    """Soft constraint (ours): summed excess [m/s] (P, S) -> (P,) of each swing's peak foot
    speed over v_max: a long step needs a long swing, or the joints pass their speed limit."""
    return np.maximum(speed - v_max, 0.0).sum(axis=1)


def box(excess: NDArray) -> NDArray:
    """Distance [scaled units] of a CMA-ES sample outside its [0, 10] box (it is clipped)."""
    return excess


HOLE_SEARCH_PENALTY = 1e3
"""Added to a hole's score in the foothold grid search: any solid cell beats every hole."""


def off_ground(heightmap, X: NDArray, Y: NDArray) -> NDArray:
    """Where (X, Y) [m] is no foothold: a hole, or off the map (bool, X's shape)."""
    return heightmap.is_hole(X, Y) | ~heightmap.contains(X, Y)


def best_offsets(costmap, heightmap, nominal: NDArray, size: tuple[float, float], step: float,
                 threshold: float = 0.8, gain: float = 1.0, pull: float = 0.1,
                 extra=None) -> NDArray:
    """Grid search of the foothold region: the offsets (S, 2) [m] that minimize the terrain term
    (cost map plus the penalty above threshold, holes at 1) around S nominal footholds (S, 2)
    [m], plus pull * (|offset| / half-size)^2 to prefer the nominal foothold among equals.

    size: (x, y) full size [m] of the region; step [m]: grid spacing; extra(k, X, Y): an
    optional further score (G,) of the cells X, Y (G,) [m] of nominal foothold k, in the terrain
    term's units (the coupled planner's kinematic look-ahead), taken on every other node.
    """
    hx, hy = size[0] / 2, size[1] / 2
    nx, ny = int(np.floor(hx / step + 1e-9)), int(np.floor(hy / step + 1e-9))
    gx = np.arange(-nx, nx + 1) * step  # centred on the nominal foothold
    gy = np.arange(-ny, ny + 1) * step
    ox, oy = (a.ravel() for a in np.meshgrid(gx, gy))
    X = nominal[:, 0:1] + ox[None, :]
    Y = nominal[:, 1:2] + oy[None, :]
    hole = off_ground(heightmap, X, Y)
    score = (terrain_each(costmap.cost(X, Y), hole, threshold, gain)
             + HOLE_SEARCH_PENALTY * hole
             + pull * ((ox / hx) ** 2 + (oy / hy) ** 2)[None, :])
    if extra is not None:
        # on every other node of the grid (the nearest for the rest): the kinematic terms
        # vary over centimetres less than the cost map's edges do, and cost ~20x more a cell
        cx = np.minimum(2 * np.round(np.arange(gx.size) / 2).astype(int), gx.size - 1)
        cy = np.minimum(2 * np.round(np.arange(gy.size) / 2).astype(int), gy.size - 1)
        ux, uy = np.unique(cx), np.unique(cy)
        coarse = (np.searchsorted(uy, cy)[:, None] * ux.size
                  + np.searchsorted(ux, cx)[None, :]).ravel()  # fine cell -> coarse cell
        CX, CY = (a.ravel() for a in np.meshgrid(gx[ux], gy[uy]))
        for k in range(len(nominal)):
            score[k] += extra(k, nominal[k, 0] + CX, nominal[k, 1] + CY)[coarse]
    best = np.argmin(score, axis=1)
    return np.stack([ox[best], oy[best]], axis=1)
