"""S(U): the trajectory of a horizon for a whole CMA-ES population, in one vectorized rollout.

From a PlanState and parameter vectors u (P, n) (planning/variables.py), :class:`HorizonModel`
rolls the cart-table closed form (planning/cart_table.py) through the horizon's phases: a Python
loop over the H phases only, each vectorized over the P candidates; everything that does not
feed the next phase (energy, support-polygon margins, pendulum lengths) is computed after the
loop for all phases at once. The resulting :class:`Trajectory` is what the cost terms read.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from locoplan.planning import cart_table
from locoplan.planning.gait import Gait
from locoplan.planning.plan import PlanState
from locoplan.planning.variables import Layout

CCW = ("lf", "lh", "rh", "rf")  # counter-clockwise order of the feet seen from above


def rot2(yaw: float) -> NDArray:
    """2-D rotation matrix of a yaw [rad]."""
    c, s = np.cos(yaw), np.sin(yaw)
    return np.array([[c, -s], [s, c]])


@dataclass
class Trajectory:
    """S(U) of a population: P candidates, H phases, K CoP samples per phase (world frame).

    T, t_end (P, H) [s]; com0, vel0, cop0, dp, com_end (P, H, 2) [m], [m/s]; vel_end (P, H, 2);
    height (P, H) [m] pendulum length used; energy (P, H) [m^2/s^3]; travel (P, H) [m] CoM
    displacement along the heading at each phase end; footholds (P, S, 3) [m] of the S swing
    phases; cop_margin (P, H, K) [m]; pend_length (P, H, 2) [m]; dcm_margin (P,) [m];
    feet (P, H, 4, 3) [m]: the feet (CCW order) at each phase start; region (P, S) [m]: how far
    each foothold lies outside the foothold region centred on the candidate's own foothold rule
    point (0 inside); reach (P, H, 2, 4) [m]: each leg's stretch (:func:`leg_stretch`) at the start
    and the end of each phase (the trunk at the CoM, level, at the nominal height above the
    phase's support plane); hfe_excess (P, H, 2, 4) [m]: the same legs' HFE angles outside
    their ranges (:func:`hfe_excess`); swing_hfe (P, S) [m]: the deepest such excess of each
    swing leg along its path (:func:`swing_points`); swing_speed (P, S) [m/s]:
    the peak foot speed of each swing (:func:`swing_peak_speed`).
    """

    T: NDArray
    t_end: NDArray
    com0: NDArray
    vel0: NDArray
    cop0: NDArray
    dp: NDArray
    com_end: NDArray
    vel_end: NDArray
    height: NDArray
    energy: NDArray | None  # None when evaluated with costs=False
    travel: NDArray
    footholds: NDArray
    cop_margin: NDArray | None  # None when evaluated with costs=False
    pend_length: NDArray | None  # None when evaluated with costs=False
    dcm_margin: NDArray | None  # None when evaluated with costs=False
    feet: NDArray
    region: NDArray
    reach: NDArray | None  # None when evaluated with costs=False
    swing_speed: NDArray | None  # None when evaluated with costs=False
    hfe_excess: NDArray | None  # None when evaluated with costs=False
    swing_hfe: NDArray | None  # None when evaluated with costs=False


def batch_distance(starts: NDArray, ends: NDArray, pts: NDArray) -> NDArray:
    """Signed distance [m] (..., K) of points (..., K, 2) to convex ccw polygons given by their
    edges starts -> ends (..., m, 2) (positive inside, by the most violated edge)."""
    d = ends - starts
    n = np.stack([-d[..., 1], d[..., 0]], axis=-1)
    n /= np.sqrt((n * n).sum(-1, keepdims=True)) + 1e-12
    c = -(n * starts).sum(-1)
    dist = np.einsum("...ki,...mi->...km", pts, n) + c[..., None, :]
    return dist.min(axis=-1)


def batch_plane(pts: NDArray) -> tuple[NDArray, NDArray]:
    """Slopes (a, b), each (P,), of the least-squares planes z = a x + b y + c through P point
    sets (P, m, 3), m >= 3, not collinear."""
    c = pts - pts.mean(axis=1, keepdims=True)
    x, y, z = c[..., 0], c[..., 1], c[..., 2]
    sxx, syy, sxy = (x * x).sum(1), (y * y).sum(1), (x * y).sum(1)
    sxz, syz = (x * z).sum(1), (y * z).sum(1)
    det = sxx * syy - sxy * sxy + 1e-12
    return (syy * sxz - sxy * syz) / det, (sxx * syz - sxy * sxz) / det


def phase_end(x0: NDArray, v0: NDArray, p0: NDArray, dp: NDArray, T: NDArray, w: NDArray
              ) -> tuple[NDArray, NDArray]:
    """cart_table.end_state in fewer numpy calls: CoM (P, 2) [m] and velocity (P, 2) [m/s] at
    t = T (P,) [s]; x0, v0, p0, dp (P, 2), w (P,) [1/s]."""
    w_, T_ = w[:, None], T[:, None]
    e = np.exp(w_ * T_)
    ei = 1.0 / e
    a = 0.5 * (x0 - p0)
    b = (v0 * T_ - dp) / (2.0 * w_ * T_)
    b1, b2 = a + b, a - b
    return b1 * e + b2 * ei + p0 + dp, w_ * (b1 * e - b2 * ei) + dp / T_


SWING_SAMPLES = np.linspace(0.0, 1.0, 17)
"""Normalized times at which :func:`swing_peak_speed` samples a swing's speed."""
SWING_CHECKS = slice(2, 15, 2)
"""The SWING_SAMPLES (every other, s = 0.125 .. 0.875) at which the swing leg's HFE is checked
(the phase ends check lift-off and touch-down)."""


def _dquintic(s: NDArray) -> NDArray:
    """Derivative in s of the rest-to-rest quintic (control/swing.py), s in [0, 1]."""
    return 30.0 * s * s * (1.0 - s) ** 2


def apex_time(knee_sign: float, window: tuple[float, float] | None) -> float:
    """Normalized time of a swing's apex (control/swing.py): mid-swing without a window (None);
    else the window's start for a leg whose knee points forward (HyQ's hind legs), its end
    for one whose knee points backward (the front legs). A knee-forward leg folds into its HFE
    stop with its foot high ahead of the hip, so it lifts early, behind the hip, and comes down
    as it passes; a knee-backward leg with its foot high behind the hip, so it lifts late."""
    if window is None:
        return 0.5
    return float(window[0] if knee_sign < 0 else window[1])


def apex_window(ccfg) -> tuple[float, float] | None:
    """controller.apex_window as (lo, hi), or None (mid-swing): read once for the executor and
    for the planner's model of the executed swing."""
    aw = ccfg.get("apex_window")
    return None if aw is None else (float(aw[0]), float(aw[1]))


def _z_profile(up: NDArray, down: NDArray, s_apex: float):
    """Height above the lift-off (..., S) and its derivative in s of the executed swing."""
    s = SWING_SAMPLES
    first = s < s_apex
    k = np.where(first, 1.0 / s_apex, 1.0 / (1.0 - s_apex))
    q = np.where(first, s * k, (s - s_apex) * k)
    b = q**3 * (10 - 15 * q + 6 * q * q)
    up, down = up[..., None], down[..., None]
    z = np.where(first, up * b, up - down * b)
    dz = np.where(first, up, down) * _dquintic(q) * k
    return z, dz


def swing_peak_speed(lift: NDArray, land: NDArray, T: NDArray, step_height: float,
                     s_apex: float = 0.5) -> NDArray:
    """Peak foot speed [m/s] of the executed swing (control/swing.py) from lift (..., 3) to land
    (..., 3) [m] in T (...) [s]: x/y one quintic over T, z a quintic up to the apex (step_height
    above the higher end; the ground between is not looked at here) until s_apex x T and one
    down after; the speed is sampled at SWING_SAMPLES."""
    apex = np.maximum(lift[..., 2], land[..., 2]) + step_height
    up, down = apex - lift[..., 2], apex - land[..., 2]
    dxy = np.sqrt(((land[..., :2] - lift[..., :2]) ** 2).sum(-1))
    _, vz = _z_profile(up, down, s_apex)
    vh = dxy[..., None] * _dquintic(SWING_SAMPLES)
    return np.sqrt(vh * vh + vz * vz).max(axis=-1) / T


def swing_points(lift: NDArray, land: NDArray, step_height: float, s_apex: float) -> NDArray:
    """The executed swing's foot centres (..., S, 3) [m] at SWING_SAMPLES (see
    :func:`swing_peak_speed`)."""
    apex = np.maximum(lift[..., 2], land[..., 2]) + step_height
    up, down = apex - lift[..., 2], apex - land[..., 2]
    z, _ = _z_profile(up, down, s_apex)
    s = SWING_SAMPLES
    b = s**3 * (10 - 15 * s + 6 * s * s)
    xy = lift[..., None, :2] + (land - lift)[..., None, :2] * b[:, None]
    return np.concatenate([xy, (lift[..., 2:3] + z)[..., None]], axis=-1)


def leg_stretch(rel_xy: NDArray, rel_z: NDArray, hfe_offset: float) -> NDArray:
    """Distance [m] from the HFE joint to the foot centre of legs whose foot lies at rel_xy
    (..., 2) (heading frame: along, across) and rel_z (...) [m] from the hip (HAA axis, along
    the trunk): the HAA turns the leg's plane about that axis, the HFE sits hfe_offset [m] from
    it in that plane, and the knee's stretch is set by what remains. Exact while the foot lies
    further from the HAA axis than the HFE joint (a leg pointing down)."""
    r = np.maximum(np.sqrt(rel_xy[..., 1] ** 2 + rel_z**2) - hfe_offset, 0.0)
    return np.sqrt(rel_xy[..., 0] ** 2 + r**2)


def hfe_angle(rel_xy: NDArray, rel_z: NDArray, hfe_offset: float, thigh: float, shank: float,
              sign: NDArray | float) -> NDArray:
    """HFE angle [rad] of legs whose foot lies as in :func:`leg_stretch`: the planar two-link
    inverse kinematics in the leg's plane, the foot direction from the HFE (positive towards -x,
    as a positive HFE turns the knee) plus sign x the angle between the thigh and the
    HFE-to-foot line (sign +1: knee pointing backward, -1: forward). Exact for HyQ's legs with
    the HAA at 0 (tests/test_kinematic_terms.py checks it against MuJoCo)."""
    r = np.maximum(np.sqrt(rel_xy[..., 1] ** 2 + rel_z**2) - hfe_offset, 0.0)
    u = rel_xy[..., 0]
    d = np.maximum(np.sqrt(u * u + r * r), 1e-9)
    cos_a = np.clip((thigh**2 + d * d - shank**2) / (2.0 * thigh * d), -1.0, 1.0)
    return np.arctan2(-u, r) + sign * np.arccos(cos_a)


def hfe_excess(rel_xy: NDArray, rel_z: NDArray, hfe_offset: float, thigh: float, shank: float,
               lo: NDArray, hi: NDArray, sign: NDArray) -> NDArray:
    """How far [m] the HFE angles (:func:`hfe_angle`) of legs placed as in :func:`leg_stretch`
    lie outside their ranges [lo, hi] (per leg, last axis of rel_z) [rad], as the arc the knee
    travels (thigh x radians)."""
    theta = hfe_angle(rel_xy, rel_z, hfe_offset, thigh, shank, sign)
    return thigh * (np.maximum(lo - theta, 0.0) + np.maximum(theta - hi, 0.0))


def neutral_lead(speed: NDArray, stance_time: NDArray) -> NDArray:
    """Foothold lead [m] ahead of the hip at touch-down so that the hip passes over the foot
    halfway through its stance (Raibert's neutral point): speed [m/s] of the CoM along the
    heading at touch-down times half the stance time [s]; any shape (broadcast)."""
    return 0.5 * speed * stance_time


class HorizonModel:
    """S(U): the horizon's trajectory for a population of parameter vectors.

    robot: RobotModel (nominal_feet, com_height); heightmap: HeightMap; gait: Gait;
    foothold_rule: where a swing foot lands before its shift df (see :func:`neutral_lead`):
    ``"neutral"``, the CoM at the end of the swing plus the nominal foot offset plus half the
    stance travel the candidate itself plans (its own CoM velocity at touch-down times the
    time until that leg swings again, from its own durations), so the leg sweeps
    symmetrically about its hip; ``"paper"``, no stance-travel term (paper.md section 3
    literally); lateral_from_path: place footholds laterally from the commanded path instead
    of the swaying CoM; samples: K CoP samples per phase for the stability term; region: (x, y)
    foothold region [m] around the rule point (the 'region' term); energy_axes: weights of the x
    and y CoM accelerations in the energy term.
    """

    def __init__(self, robot, heightmap, gait: Gait, foothold_rule: str,
                 lateral_from_path: bool, samples: int,
                 region: tuple[float, float] = (0.34, 0.28),
                 energy_axes: tuple[float, float] = (1.0, 1.0),
                 apex_window: tuple[float, float] | None = None) -> None:
        self.hm = heightmap
        self.energy_axes = np.array(energy_axes, float)
        self.half_region = np.array(region, float) / 2
        # Hips relative to the CoM (x, y) and to the ground under the CoM less the foot radius
        # (z): a foot's contact point p is reach = |hips_rel + (com, ground) - p| from its hip.
        off = np.asarray(robot.com_offset, float)
        self.hips_rel = np.array([[*(robot.hips[leg][:2] - off[:2]),
                                   robot.base_height + robot.hips[leg][2] - robot.foot_radius]
                                  for leg in CCW])
        self.leg_reach = float(robot.leg_reach)
        self.hfe_offset = float(robot.hfe_offset)
        self.thigh, self.shank = float(robot.thigh), float(robot.shank)
        self.hfe_lo = np.array([robot.hfe_range[leg][0] for leg in CCW])
        self.hfe_hi = np.array([robot.hfe_range[leg][1] for leg in CCW])
        self.knee_sign = np.array([robot.knee_sign[leg] for leg in CCW])
        self.apex_s = np.array([apex_time(sg, apex_window) for sg in self.knee_sign])
        self.gait = gait
        self.h_nom = float(robot.com_height)
        self.rule_code = {"paper": 0, "neutral": 1, "command": 2}[foothold_rule]
        self.neutral = self.rule_code > 0
        self.offsets = {leg: np.asarray(robot.nominal_feet[leg][:2], float) for leg in CCW}
        self.lateral_from_path = lateral_from_path
        self.s = np.linspace(0.0, 1.0, max(2, int(samples)))
        self.support = {leg: [i for i, lg in enumerate(CCW) if lg != leg]
                        for leg in (*CCW, None)}
        # Edges of each phase's support polygon as (from, to) foot indices in CCW order; a
        # triangle repeats its first edge so that every phase has four.
        edges = []
        for leg in gait.sequence:
            sup = self.support[None if leg == "stance" else leg]
            e = [(sup[k], sup[(k + 1) % len(sup)]) for k in range(len(sup))]
            edges.append((e + e)[:4])
        self._edges = np.array(edges)  # (n_phases, 4, 2)

    def phase_edges(self, layout: Layout) -> NDArray:
        """(H, 4, 2) support-polygon edges of the layout's phases, as CCW foot indices."""
        return self._edges[np.asarray(layout.phase_index) % len(self._edges)]

    def simulate(self, u: NDArray, layout: Layout, state: PlanState,
                 fixed_footholds: NDArray | None = None, xi_ref: NDArray | None = None,
                 anchors: NDArray | None = None, costs: bool = True) -> Trajectory:
        """Roll out u (P, n). costs=False: the motion only (T, CoM, CoP, feet, footholds,
        height); the fields only cost terms read (energy, margins, reach, swing checks) are None.
        The motion is computed by the same operations either way (bitwise the same).
        fixed_footholds (H, 2) [m]: world footholds (decoupled planner) used instead of CoM + offset
        + df for the swing phases (rows of stance phases unused). anchors (H, 2) [m]: world points
        the foothold shifts df are relative to (one per swing, the same for every candidate),
        instead of each candidate's own rule point; the rule point then only bounds the foothold
        through ``Trajectory.region``.

        xi_ref (H, 2) [m]: if given, the CoP entries of u are not the shifts dp but offsets of
        the DCM (xi = x + x'/w) at each phase end from xi_ref; the linear CoP shift that
        reaches xi_ref + offset from the candidate's own phase-start state is solved in closed
        form. Same trajectories, without the e^{w t} sensitivity of dp over the horizon.
        """
        T, dp, df = layout.split(u)
        if xi_ref is not None:
            target = xi_ref[None] + dp
            dp = np.empty_like(dp)
        P, H = T.shape
        R = rot2(state.yaw)
        heading, lateral = R[:, 0], R[:, 1]
        feet = np.empty((P, H + 1, 4, 3))
        feet[:, 0] = [state.feet[leg] for leg in CCW]
        x = np.empty((P, H + 1, 2))  # CoM at each phase start (and the horizon end)
        v = np.empty((P, H + 1, 2))
        p = np.empty((P, H + 1, 2))
        x[:, 0], v[:, 0], p[:, 0] = state.com, state.com_vel, state.cop
        if layout.cop0_idx is not None:
            p[:, 0] += u[:, layout.cop0_idx]
        p[:, 1:] = p[:, :1] + np.cumsum(dp, axis=1)
        slope = np.empty((P, H, 2))
        w = np.empty((P, H))
        region = np.zeros((P, H))
        reach = np.zeros((P, H, 2, 4))
        hfe_out = np.zeros((P, H, 2, 4))
        swing_speed = np.zeros((P, H))
        swing_hfe = np.zeros((P, H))
        if self.neutral:  # time each leg stays in stance after its touch-down (P, H) [s]
            stance_time = T.mean(axis=1, keepdims=True) * self.gait.n_phases - T
        for j, leg in enumerate(layout.swing_leg):
            fj = feet[:, j]
            feet[:, j + 1] = fj
            sup = fj[:, self.support[leg]]
            a, b = batch_plane(sup)
            plane_c = sup.mean(axis=1)  # (P, 3): a point of the support plane
            slope[:, j, 0], slope[:, j, 1] = a, b
            dx = x[:, j] - p[:, j]
            h = self.h_nom + a * dx[:, 0] + b * dx[:, 1]
            w[:, j] = wj = np.sqrt(cart_table.GRAVITY
                                   / np.clip(h, 0.5 * self.h_nom, 1.5 * self.h_nom))
            if xi_ref is not None:
                e, wT = np.exp(wj * T[:, j])[:, None], (wj * T[:, j])[:, None]
                xi = x[:, j] + v[:, j] / wj[:, None]
                dp[:, j] = (target[:, j] - p[:, j] - (xi - p[:, j]) * e) * wT / (wT + 1 - e)
                p[:, j + 1] = p[:, j] + dp[:, j]
            x[:, j + 1], v[:, j + 1] = phase_end(x[:, j], v[:, j], p[:, j], dp[:, j], T[:, j], wj)
            if leg is not None:
                i = CCW.index(leg)
                xe = x[:, j + 1]
                rule = xe + self.offsets[leg] @ R.T  # the foothold rule's point (P, 2)
                if self.neutral:
                    speed = (np.full(P, self.gait.velocity) if self.rule_code == 2
                             else v[:, j + 1] @ heading)
                    lead = neutral_lead(speed, stance_time[:, j])
                    rule = rule + lead[:, None] * heading
                if self.lateral_from_path:
                    off = xe @ lateral - state.lateral_ref * lateral[1]
                    rule = rule - off[:, None] * lateral
                if fixed_footholds is not None:
                    xy = np.broadcast_to(fixed_footholds[j], (P, 2))
                elif anchors is not None:
                    xy = anchors[j] + df[:, j] @ R.T
                else:
                    xy = rule + df[:, j] @ R.T
                rel = np.abs((xy - rule) @ R)  # heading frame
                region[:, j] = np.sqrt((np.maximum(rel - self.half_region, 0.0) ** 2).sum(-1))
                feet[:, j + 1, i, :2] = xy
                feet[:, j + 1, i, 2] = self.hm.height(xy[:, 0], xy[:, 1])
                if not costs:
                    continue
                swing_speed[:, j] = swing_peak_speed(feet[:, j, i], feet[:, j + 1, i], T[:, j],
                                                     self.gait.step_height, self.apex_s[i])
                # the swing leg's HFE along its path, the hip moving linearly with the CoM
                pts = swing_points(feet[:, j, i], feet[:, j + 1, i], self.gait.step_height,
                                   self.apex_s[i])[:, SWING_CHECKS]  # (P, 7, 3)
                sk = SWING_SAMPLES[None, SWING_CHECKS, None]
                cs = x[:, j, None, :] + (x[:, j + 1, None, :] - x[:, j, None, :]) * sk
                gs = (plane_c[:, None, 2] + a[:, None] * (cs[..., 0] - plane_c[:, None, 0])
                      + b[:, None] * (cs[..., 1] - plane_c[:, None, 1]))
                rel_xy = (pts[..., :2] - cs - self.hips_rel[i, :2] @ R.T) @ R
                ex = hfe_excess(rel_xy, pts[..., 2] - gs - self.hips_rel[i, 2], self.hfe_offset,
                                self.thigh, self.shank, self.hfe_lo[i], self.hfe_hi[i],
                                self.knee_sign[i])
                swing_hfe[:, j] = ex.max(axis=-1)
            if not costs:
                continue
            for end, (cj, fk) in enumerate(((x[:, j], fj), (x[:, j + 1], feet[:, j + 1]))):
                ground = (plane_c[:, 2] + a * (cj[:, 0] - plane_c[:, 0])
                          + b * (cj[:, 1] - plane_c[:, 1]))
                hxy = cj[:, None, :] + self.hips_rel[None, :, :2] @ R.T
                hz = ground[:, None] + self.hips_rel[None, :, 2]
                rel_xy, rel_z = (fk[..., :2] - hxy) @ R, fk[..., 2] - hz
                reach[:, j, end] = leg_stretch(rel_xy, rel_z, self.hfe_offset)
                hfe_out[:, j, end] = hfe_excess(rel_xy, rel_z, self.hfe_offset, self.thigh,
                                                self.shank, self.hfe_lo, self.hfe_hi,
                                                self.knee_sign)
        # Everything below is batched over all phases at once.
        x0, p0 = x[:, :-1], p[:, :-1]
        h = self.h_nom + ((x0 - p0) * slope).sum(-1)
        swings = [j for j, leg in enumerate(layout.swing_leg) if leg is not None]
        fh = feet[:, [j + 1 for j in swings], [CCW.index(layout.swing_leg[j]) for j in swings]]
        if not costs:
            return Trajectory(
                T=T, t_end=np.cumsum(T, axis=1), com0=x0, vel0=v[:, :-1], cop0=p0, dp=dp,
                com_end=x[:, 1:], vel_end=v[:, 1:], height=h, energy=None,
                travel=(x[:, 1:] - x[:, :1]) @ heading, footholds=fh, cop_margin=None,
                pend_length=None, dcm_margin=None, feet=feet[:, :-1], region=region[:, swings],
                reach=None, hfe_excess=None, swing_speed=None, swing_hfe=None,
            )
        energy = cart_table.energy(x0, v[:, :-1], p0, dp, T, w, self.energy_axes)
        dxe = x[:, 1:] - p[:, 1:]
        he = self.h_nom + (dxe * slope).sum(-1)
        pend = np.stack([np.sqrt(((x0 - p0) ** 2).sum(-1) + h * h),
                         np.sqrt((dxe * dxe).sum(-1) + he * he)], axis=-1)
        poly = feet[:, :-1, :, :2]
        sel = np.arange(H)[:, None]
        edges = self.phase_edges(layout)
        starts, ends = poly[:, sel, edges[..., 0]], poly[:, sel, edges[..., 1]]
        samples = p0[:, :, None, :] + self.s[None, None, :, None] * dp[:, :, None, :]
        cop_margin = batch_distance(starts, ends, samples)
        xi = x[:, -1] + v[:, -1] / w[:, -1:]
        last = feet[:, -1, :, :2]
        dcm_margin = batch_distance(last, np.roll(last, -1, axis=1), xi[:, None, :])[:, 0]
        return Trajectory(
            T=T, t_end=np.cumsum(T, axis=1), com0=x0, vel0=v[:, :-1], cop0=p0, dp=dp,
            com_end=x[:, 1:], vel_end=v[:, 1:], height=h, energy=energy,
            travel=(x[:, 1:] - x[:, :1]) @ heading, footholds=fh, cop_margin=cop_margin,
            pend_length=pend, dcm_margin=dcm_margin, feet=feet[:, :-1],
            region=region[:, swings], reach=reach, hfe_excess=hfe_out,
            swing_speed=swing_speed[:, swings], swing_hfe=swing_hfe[:, swings],
        )


