"""S(U): the trajectory of a horizon for a whole CMA-ES population, in one vectorized rollout.

From a PlanState and parameter vectors u (P, n) (planning/variables.py), :class:`HorizonModel`
rolls the cart-table closed form (planning/cart_table.py) through the horizon's phases: a Python
loop over the H phases only, each vectorized over the P candidates; everything that does not
feed the next phase (energy, support-polygon margins, pendulum lengths) is computed after the
loop for all phases at once. The resulting :class:`Trajectory` is what the cost terms read.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from itertools import pairwise
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

from locoplan.planning import cart_table, costs
from locoplan.planning.gait import Gait
from locoplan.planning.plan import PlanState
from locoplan.planning.variables import Layout

if TYPE_CHECKING:
    from locoplan.control.params import ControllerParams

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
    the peak foot speed of each swing (:func:`swing_peak_speed`); clearance (P, H, 2, 4) [m]:
    how deep the legs on the ground dip into the terrain (:func:`leg_clearance`) at both ends
    of each phase, as reach; swing_clearance (P, S) [m]: the deepest such dip of each swing leg
    along its path; next_swing (P, S) [m]: the deepest HFE excess plus the deepest dip of each
    swing leg's next swing, from its foothold one stride on at the commanded speed.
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
    clearance: NDArray | None  # None when evaluated with costs=False
    swing_clearance: NDArray | None  # None when evaluated with costs=False
    next_swing: NDArray | None  # None when evaluated with costs=False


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
    """Slopes (a, b), each (...), of the least-squares planes z = a x + b y + c through point
    sets (..., m, 3), m >= 3, not collinear."""
    c = pts - pts.mean(axis=-2, keepdims=True)
    x, y, z = c[..., 0], c[..., 1], c[..., 2]
    sxx, syy, sxy = (x * x).sum(-1), (y * y).sum(-1), (x * y).sum(-1)
    sxz, syz = (x * z).sum(-1), (y * z).sum(-1)
    det = sxx * syy - sxy * sxy + 1e-12
    return (syy * sxz - sxy * syz) / det, (sxx * syz - sxy * sxz) / det


def stance_frame(feet: NDArray, com: NDArray, heading: NDArray, follow: float
                 ) -> tuple[NDArray, NDArray]:
    """Ground height (...) [m] under the CoM com (..., 2) and trunk pitch (...) [rad, nose up
    positive] the executor (control/executor.py) gives the trunk over the plane fitted through
    the four contact points feet (..., 4, 3): the plane's height at the CoM (the CoM
    height is robot.com_height above it) and follow x its slope along the heading."""
    a, b = batch_plane(feet)
    c = feet.mean(axis=-2)
    ground = c[..., 2] + a * (com[..., 0] - c[..., 0]) + b * (com[..., 1] - c[..., 1])
    return ground, follow * np.arctan(a * heading[0] + b * heading[1])


def trunk_relative(foot: NDArray, com: NDArray, ground: NDArray, pitch: NDArray, hip: NDArray,
                   h_com: float, R: NDArray) -> tuple[NDArray, NDArray]:
    """Foot centres foot (..., 3) [m] relative to their hip in the trunk's frame: (along,
    across) (..., 2) and up (...) [m], the trunk's CoM at com (..., 2), h_com above ground (...),
    pitched by pitch (...) [rad, nose up]; hip (3,) or one per foot (..., 3): the hip's (along,
    across) from the CoM and its height above the ground less the foot radius, standing level
    (HorizonModel.hips_rel)."""
    ca, sp = np.cos(pitch), np.sin(pitch)
    hz = hip[..., 2] - h_com
    along = hip[..., 0] * ca - hz * sp
    d = foot[..., :2] - com
    du = d @ R[:, 0] - along
    dw = d @ R[:, 1] - hip[..., 1]
    dz = foot[..., 2] - (ground + h_com + hip[..., 0] * sp + hz * ca)
    return np.stack([du * ca + dz * sp, dw], axis=-1), dz * ca - du * sp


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
NEXT_CHECKS = slice(4, 13, 4)
"""The SWING_SAMPLES (s = 0.25, 0.5, 0.75) at which a foothold's next swing is checked (a
look-ahead, coarser than the planned swings' checks)."""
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


def _quintic_blend(q: NDArray) -> NDArray:
    """control/swing.py's rest-to-rest quintic, on arrays."""
    return q**3 * (10 - 15 * q + 6 * q * q)


_BLEND = _quintic_blend(SWING_SAMPLES)
"""The swing's x/y quintic at SWING_SAMPLES."""


def _z_profile(up: NDArray, down: NDArray, s_apex):
    """Height above the lift-off (..., S) and its derivative in s of the executed swing; s_apex
    a scalar or (...)."""
    s = SWING_SAMPLES
    sa = np.asarray(s_apex, float)[..., None]
    first = s < sa
    k = np.where(first, 1.0 / sa, 1.0 / (1.0 - sa))
    q = np.where(first, s * k, (s - sa) * k)
    b = _quintic_blend(q)
    up, down = up[..., None], down[..., None]
    z = np.where(first, up * b, up - down * b)
    dz = np.where(first, up, down) * _dquintic(q) * k
    return z, dz


OBSTACLE_STEP = 0.005
"""[m] ground this far above a swing's lift-off (while rising) or touch-down (while coming
down) is an obstacle the foot must clear by SwingShape.clearance (our choice)."""


@dataclass(frozen=True)
class SwingShape:
    """How the executed swing (control/swing.py) clears the ground, shared by the executor and
    the planner's model of it.

    apex_s: (4,) each CCW leg's default apex time (:func:`apex_time`); options: the apex times
    a swing may move to when the default cannot clear an obstacle (the window's ends and
    middle); clearance [m]: the foot's sole over an obstacle; extra [m]: the most the apex may
    rise above its default (step_height over the highest ground on the path); radius [m]: the
    foot's (the path's ground is the terrain dilated by it); noise_sigmas: on a map that carries
    a height uncertainty sigma (HeightMap.noise_std), ground must rise this many sigmas above the
    ends before it raises the apex (:func:`swing_shape`)."""

    apex_s: NDArray
    options: tuple[float, ...]
    clearance: float
    extra: float
    radius: float
    noise_sigmas: float = 0.0

    @staticmethod
    def from_config(params: ControllerParams, knee_sign: NDArray, foot_radius: float
                    ) -> SwingShape:
        """From the controller's parameters (apex_window, swing_clearance, swing_apex_extra,
        swing_noise_sigmas), for legs with these knee signs (CCW order) and this foot radius."""
        window = params.apex_window
        options = (0.5,) if window is None else (window[0], 0.5 * (window[0] + window[1]),
                                                 window[1])
        return SwingShape(np.array([apex_time(sg, window) for sg in knee_sign]), options,
                          params.swing_clearance, params.swing_apex_extra,
                          float(foot_radius), params.swing_noise_sigmas)


def _required_apex(inner: NDArray, z0: NDArray, z1: NDArray, sa: float, clearance: float,
                   near: NDArray, tol: float = 0.0) -> NDArray:
    """Lowest apex (...) [m] with which a swing of apex time sa keeps its sole clearance above
    every obstacle among the path's interior ground samples inner (..., S - 2) (-inf: none);
    near (...): the fraction of the step, from either end, that is the foot's own footprint
    (not an obstacle: on a perceived map its noise would be); tol [m]: ground must rise this much
    more above the end (OBSTACLE_STEP + tol) to be an obstacle (the map's noise)."""
    si = SWING_SAMPLES[1:-1]
    first = si < sa
    q = np.where(first, _quintic_blend(np.minimum(si / sa, 1.0)),
                 _quintic_blend(np.clip((si - sa) / (1.0 - sa), 0.0, 1.0)))
    zref = np.where(first, z0[..., None], z1[..., None])
    need = inner + clearance
    req = np.where(first, zref + (need - zref) / np.maximum(q, 1e-9),
                   (need - zref * q) / np.maximum(1.0 - q, 1e-9))
    b = _BLEND[1:-1]
    away = np.where(first, b >= near[..., None], 1.0 - b >= near[..., None])
    return np.where((inner > zref + (OBSTACLE_STEP + tol)) & away, req, -np.inf).max(axis=-1)


def swing_shape(lift: NDArray, land: NDArray, height, step_height: float, s_default: float,
                shape: SwingShape, noise_std: float = 0.0) -> tuple[NDArray, NDArray]:
    """Apex height (...) [m] and apex time (...) of the executed swing between the contact points
    lift and land (..., 3) [m] over the ground height(x, y) a foot meets (the terrain dilated by the
    foot's radius, HeightMap.dilated): the apex step_height above the highest of the ends and the
    ground along the path, at s_default; where that would not clear an obstacle on the path (ground
    above the lift-off while rising, above the touch-down while coming down, beyond the foot's
    diameter from either end) by shape.clearance, the apex time among shape.options that needs the
    lowest apex, and the apex raised to what it needs, by at most shape.extra. A foot just before a
    riser must be over its edge before it gets there: a late apex (a front leg's) reaches the edge
    at half height. On a map with a height uncertainty noise_std [m] (HeightMap.noise_std) the
    path's ground counts only where it rises shape.noise_sigmas x noise_std above the ends, in
    both rules: the highest of a few dozen noisy cells along a path is noise, not an obstacle."""
    tol = shape.noise_sigmas * noise_std
    d = land[..., :2] - lift[..., :2]
    xy = lift[..., None, :2] + d[..., None, :] * _BLEND[1:-1, None]
    inner = height(xy[..., 0], xy[..., 1])
    z0, z1 = lift[..., 2], land[..., 2]
    apex0 = np.maximum(np.maximum(z0, z1), inner.max(axis=-1) - tol) + step_height
    # the foot's own footprint at either end (its diameter) is not an obstacle
    near = 2.0 * shape.radius / np.maximum(np.sqrt((d * d).sum(-1)), 1e-9)
    req = _required_apex(inner, z0, z1, s_default, shape.clearance, near, tol)
    best_s = np.full(np.shape(z0), float(s_default))
    best = req
    for sa in shape.options:
        r = _required_apex(inner, z0, z1, sa, shape.clearance, near, tol)
        better = r < best - 1e-12
        best_s, best = np.where(better, sa, best_s), np.where(better, r, best)
    ok = req <= apex0
    apex = np.where(ok, apex0, np.minimum(np.maximum(best, apex0), apex0 + shape.extra))
    return apex, np.where(ok, float(s_default), best_s)


def swing_peak_speed(lift: NDArray, land: NDArray, T: NDArray, apex: NDArray,
                     s_apex=0.5) -> NDArray:
    """Peak foot speed [m/s] of the executed swing (control/swing.py) from lift (..., 3) to land
    (..., 3) [m] in T (...) [s]: x/y one quintic over T, z a quintic up to the apex (...) [m]
    (:func:`swing_shape`) until s_apex (scalar or (...)) x T and one down after; the speed is
    sampled at SWING_SAMPLES."""
    up, down = apex - lift[..., 2], apex - land[..., 2]
    dxy = np.sqrt(((land[..., :2] - lift[..., :2]) ** 2).sum(-1))
    _, vz = _z_profile(up, down, s_apex)
    vh = dxy[..., None] * _dquintic(SWING_SAMPLES)
    return np.sqrt(vh * vh + vz * vz).max(axis=-1) / T


def swing_points(lift: NDArray, land: NDArray, apex: NDArray, s_apex) -> NDArray:
    """The executed swing's contact points (..., S, 3) [m] at SWING_SAMPLES (see
    :func:`swing_peak_speed`)."""
    up, down = apex - lift[..., 2], apex - land[..., 2]
    z, _ = _z_profile(up, down, s_apex)
    xy = lift[..., None, :2] + (land - lift)[..., None, :2] * _BLEND[:, None]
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


LEG_SAMPLES = ((0.25, "shank"), (0.5, "shank"), (0.75, "shank"), (1.0, "thigh"), (1.5, "thigh"))
"""Points of a leg that :func:`leg_clearance` holds above the terrain: (position along the
foot -> knee -> HFE line, 0 the foot centre, 1 the knee, 2 the HFE; the capsule whose radius
applies). The knee takes the thigh's (larger) radius. The points see the terrain dilated by half
the shank's sample spacing (:func:`leg_ground_radius`), so that an edge between two points is
seen by the nearer one: with the shank sampled at its thirds on the bare map, a hind foot 11 cm
before a 10 cm riser rested its shank on the edge while every point cleared it."""


def leg_ground_radius(shank: float, resolution: float) -> float:
    """[m] the radius by which the terrain the leg points meet is dilated (HeightMap.dilated):
    half the largest spacing of the :data:`LEG_SAMPLES` on the shank (foot centre to knee),
    rounded up to whole cells of the map (an edge lies anywhere between two nodes)."""
    pos = [0.0] + [p for p, _part in LEG_SAMPLES if p <= 1.0]
    half = 0.5 * shank * max(b - a for a, b in pairwise(pos))
    return math.ceil(half / resolution - 1e-9) * resolution


def leg_points(rel_xy: NDArray, rel_z: NDArray, foot: NDArray, heading: NDArray,
               pitch: NDArray, hfe_offset: float, thigh: float, shank: float,
               sign: NDArray | float) -> NDArray:
    """World positions (..., len(LEG_SAMPLES), 3) [m] of the :data:`LEG_SAMPLES` of legs placed
    as in :func:`leg_stretch` with their foot centres at foot (..., 3) [m] (rel_xy, rel_z in
    the trunk's frame, :func:`trunk_relative`); heading (2,) the trunk's heading; pitch (...)
    [rad] its nose-up pitch. The knee from the planar inverse kinematics of :func:`hfe_angle`;
    the leg's plane is the trunk's sagittal plane, tilted only by the HAA (its vertical share
    -rel_z / |(rel_y, rel_z)|): exact for the knee's height and position along the heading with
    the HAA at 0 (tests/test_kinematic_terms.py checks it against MuJoCo); across the heading
    the points are taken at the foot's."""
    u, w = rel_xy[..., 0], rel_xy[..., 1]
    rho = np.sqrt(w * w + rel_z**2)
    r = np.maximum(rho - hfe_offset, 0.0)
    th = hfe_angle(rel_xy, rel_z, hfe_offset, thigh, shank, sign)
    uk, rk = -thigh * np.sin(th), thigh * np.cos(th)
    cz = -rel_z / np.maximum(rho, 1e-9)
    ca, sp = np.cos(pitch), np.sin(pitch)
    out = np.empty((*np.shape(u), len(LEG_SAMPLES), 3))
    for k, (pos, _) in enumerate(LEG_SAMPLES):
        if pos <= 1.0:
            up, rp = u + (uk - u) * pos, r + (rk - r) * pos
        else:
            up, rp = uk * (2.0 - pos), rk * (2.0 - pos)
        du, dz = up - u, (r - rp) * cz  # from the foot, trunk frame
        along = du * ca - dz * sp
        out[..., k, 0] = foot[..., 0] + along * heading[0]
        out[..., k, 1] = foot[..., 1] + along * heading[1]
        out[..., k, 2] = foot[..., 2] + du * sp + dz * ca
    return out


def leg_clearance(rel_xy: NDArray, rel_z: NDArray, foot: NDArray, heading: NDArray,
                  pitch: NDArray, height, hfe_offset: float, thigh: float, shank: float,
                  sign: NDArray | float, radii: dict[str, float], margin: float) -> NDArray:
    """How deep [m] (...) the leg's :data:`LEG_SAMPLES` (:func:`leg_points`) dip below their
    capsule's radius plus margin above the terrain height(x, y) [m], summed. A hind knee points
    forward: a hind foot planned just before a riser puts its shank across the edge; a front
    foot just past a riser going down, the same."""
    pts = leg_points(rel_xy, rel_z, foot, heading, pitch, hfe_offset, thigh, shank, sign)
    rad = np.array([radii[part] for _, part in LEG_SAMPLES])
    dip = np.maximum(height(pts[..., 0], pts[..., 1]) + rad + margin - pts[..., 2], 0.0)
    out = np.zeros(dip.shape[:-1])
    for k in range(len(LEG_SAMPLES)):  # in order, as the kernel adds them
        out += dip[..., k]
    return out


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
                 swing: SwingShape | None = None,
                 leg_clearance: float = 0.0, attitude_follow: float = 0.0) -> None:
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
        self.swing = swing if swing is not None else SwingShape(
            np.full(4, 0.5), (0.5,), 0.0, 0.0, float(robot.foot_radius))
        self.apex_s = self.swing.apex_s
        self.foot_radius = float(robot.foot_radius)
        self.radii = {"shank": float(robot.shank_radius), "thigh": float(robot.thigh_radius)}
        self.leg_margin = float(leg_clearance)  # [m] on top of the capsules' radii
        self.follow = float(attitude_follow)  # the trunk's pitch: this x the 4-foot plane's
        self.set_map(heightmap)  # the map and what a swing's foot and the leg points meet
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

    def set_map(self, heightmap) -> None:
        """Roll out on this height map from now on: the ground, what a swing's foot meets (the
        map dilated by the foot's radius) and what the leg points meet (dilated by
        :func:`leg_ground_radius`)."""
        self.hm = heightmap
        self.foot_ground = heightmap.dilated(self.foot_radius)
        self.leg_ground = heightmap.dilated(leg_ground_radius(self.shank, heightmap.resolution))

    def _legs(self, foot: NDArray, com: NDArray, ground: NDArray, pitch: NDArray, i,
              R: NDArray) -> tuple[NDArray, NDArray, NDArray]:
        """(HFE excess, stretch, dip into the terrain) (...) [m] of leg(s) i (an index, or
        slice(None) for all four on the last axis) with contact points foot (..., 3), the trunk
        as in :func:`trunk_relative`."""
        hips = self.hips_rel[i]
        if hips.ndim == 2:  # the four legs on the last axis of foot
            com, ground, pitch = com[..., None, :], ground[..., None], pitch[..., None]
        rel_xy, rel_z = trunk_relative(foot, com, ground, pitch, hips, self.h_nom, R)
        ex = hfe_excess(rel_xy, rel_z, self.hfe_offset, self.thigh, self.shank, self.hfe_lo[i],
                        self.hfe_hi[i], self.knee_sign[i])
        dip = leg_clearance(rel_xy, rel_z, foot + np.array([0.0, 0.0, self.foot_radius]),
                            R[:, 0], pitch, self.leg_ground.height, self.hfe_offset, self.thigh,
                            self.shank, self.knee_sign[i], self.radii, self.leg_margin)
        return ex, leg_stretch(rel_xy, rel_z, self.hfe_offset), dip

    def _swing_checks(self, lift: NDArray, land: NDArray, apex: NDArray, s_apex: NDArray,
                      c0: NDArray, c1: NDArray, frame0: tuple[NDArray, NDArray],
                      frame1: tuple[NDArray, NDArray], i: int, R: NDArray,
                      checks: slice = SWING_CHECKS) -> tuple[NDArray, NDArray]:
        """The deepest HFE excess (:func:`hfe_excess`) and the deepest dip into the terrain
        (:func:`leg_clearance`), each (P,) [m], of leg i swinging from lift to land (P, 3)
        (contact points) with apex (P,) at s_apex (P,), at SWING_CHECKS, its hip moving linearly
        from CoM c0 to c1 (P, 2), the ground under the CoM and the trunk's pitch blending from
        frame0 to frame1 (each (ground, pitch) (P,), :func:`stance_frame`) as the executor
        blends them (the swing's x/y quintic); at the SWING_SAMPLES of checks."""
        pts = swing_points(lift, land, apex, s_apex)[:, checks]  # (P, C, 3)
        sk = SWING_SAMPLES[checks]
        bk = _BLEND[checks]
        cs = c0[:, None, :] + (c1[:, None, :] - c0[:, None, :]) * sk[None, :, None]
        gs = frame0[0][:, None] + (frame1[0] - frame0[0])[:, None] * bk
        ps = frame0[1][:, None] + (frame1[1] - frame0[1])[:, None] * bk
        ex, _, dip = self._legs(pts, cs, gs, ps, i, R)
        return ex.max(axis=-1), dip.max(axis=-1)

    def _next_swing(self, i: int, feet_end: NDArray, T: NDArray, stance_time: NDArray,
                    com: NDArray, R: NDArray) -> NDArray:
        """HFE excess plus dip (P,) [m] of leg i at its next lift-off and along its next swing
        (Trajectory.next_swing): from its contact point in feet_end (P, 4, 3), after
        stance_time (P,) [s] of stance at the commanded speed from the CoM com (P, 2), a swing
        of T (P,) [s] one stride on."""
        vc, heading = self.gait.velocity, R[:, 0]
        here = feet_end[:, i]
        lead_l = vc * stance_time
        nxt = np.empty_like(here)
        nxt[:, :2] = here[:, :2] + (lead_l + vc * T)[:, None] * heading
        away = costs.off_ground(self.hm, nxt[:, 0], nxt[:, 1])
        nxt[:, 2] = np.where(away, here[:, 2], self.hm.height(nxt[:, 0], nxt[:, 1]))
        apex, s_apex = swing_shape(here, nxt, self.foot_ground.height, self.gait.step_height,
                                   self.apex_s[i], self.swing, self.hm.noise_std)
        c_lift = com + lead_l[:, None] * heading
        c_land = c_lift + (vc * T)[:, None] * heading
        after = feet_end.copy()
        after[:, i] = nxt
        lift = stance_frame(feet_end, c_lift, heading, self.follow)
        h, d = self._swing_checks(here, nxt, apex, s_apex, c_lift, c_land, lift,
                                  stance_frame(after, c_land, heading, self.follow), i, R,
                                  NEXT_CHECKS)
        # and the leg at its lift-off, the hip furthest past its foot (a hind shank over a
        # riser's edge just ahead of the foot)
        h0, _, d0 = self._legs(here, c_lift, *lift, i, R)
        return h + d + h0 + d0

    def foothold_checks(self, i: int, cells: NDArray, com: NDArray, feet: NDArray, T: float,
                        stance_time: float, R: NDArray) -> tuple[NDArray, NDArray]:
        """For the initial guess's foothold search: leg i landing on each of the contact points
        cells (G, 3) [m] with the CoM at com (2,), the other feet as in feet (4, 3) (CCW),
        after a swing of T [s] and then stance_time [s] in stance: its dip into the terrain
        there (:func:`leg_clearance`) and its next swing's HFE excess plus dip (as
        ``Trajectory.next_swing``), each (G,) [m]."""
        G = len(cells)
        fe = np.repeat(np.asarray(feet, float)[None], G, axis=0)
        fe[:, i] = cells
        c = np.broadcast_to(com, (G, 2))
        ground, pitch = stance_frame(fe, c, R[:, 0], self.follow)
        _, _, dip = self._legs(cells, c, ground, pitch, i, R)
        nxt = self._next_swing(i, fe, np.full(G, T), np.full(G, stance_time), c, R)
        return dip, nxt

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
        clear = np.zeros((P, H, 2, 4))
        swing_clear = np.zeros((P, H))
        next_swing = np.zeros((P, H))
        if self.neutral:  # time each leg stays in stance after its touch-down (P, H) [s]
            stance_time = T.mean(axis=1, keepdims=True) * self.gait.n_phases - T
        for j, leg in enumerate(layout.swing_leg):
            fj = feet[:, j]
            feet[:, j + 1] = fj
            sup = fj[:, self.support[leg]]
            a, b = batch_plane(sup)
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
                apex, s_apex = swing_shape(feet[:, j, i], feet[:, j + 1, i],
                                           self.foot_ground.height, self.gait.step_height,
                                           self.apex_s[i], self.swing, self.hm.noise_std)
                swing_speed[:, j] = swing_peak_speed(feet[:, j, i], feet[:, j + 1, i], T[:, j],
                                                     apex, s_apex)
                # the swing leg's HFE and its dip into the terrain along its path
                frame0 = stance_frame(fj, x[:, j], heading, self.follow)
                frame1 = stance_frame(feet[:, j + 1], xe, heading, self.follow)
                swing_hfe[:, j], swing_clear[:, j] = self._swing_checks(
                    feet[:, j, i], feet[:, j + 1, i], apex, s_apex, x[:, j], xe, frame0, frame1,
                    i, R)
                # ...and along its next swing, one stride on at the commanded speed, as far
                # as the terrain there is known now (beyond the horizon: the foothold must
                # let the leg get out of where it lands, e.g. not just before a riser)
                next_swing[:, j] = self._next_swing(
                    i, feet[:, j + 1], T[:, j], T.mean(axis=1) * self.gait.n_phases - T[:, j],
                    xe, R)
            if not costs:
                continue
            for end, (cj, fk) in enumerate(((x[:, j], fj), (x[:, j + 1], feet[:, j + 1]))):
                ground, pitch = stance_frame(fk, cj, heading, self.follow)
                ex, stretch, dip = self._legs(fk, cj, ground, pitch, slice(None), R)
                reach[:, j, end], hfe_out[:, j, end], clear[:, j, end] = stretch, ex, dip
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
                clearance=None, swing_clearance=None, next_swing=None,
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
            clearance=clear, swing_clearance=swing_clear[:, swings],
            next_swing=next_swing[:, swings],
        )


