"""The planner's objective compiled with numba: S(U) and every cost term in one pass.

:meth:`HorizonModel.simulate <locoplan.planning.horizon.HorizonModel.simulate>` plus
:meth:`CoupledPlanner.terms <locoplan.planning.coupled.CoupledPlanner.terms>` in numpy cost a
fixed 4-5 ms per call on this project's 2-core machine (a Python loop over the phases, each a few
dozen small numpy calls), whatever the population. CMA-ES calls the objective once per
generation, so that fixed cost bounded the search a replan could afford. This kernel does the
same arithmetic candidate by candidate in compiled loops (no temporaries), and returns the
weighted total and the unweighted terms. The numpy version stays the reference: tests/
test_kernel.py checks the two agree on random populations of every planner variant.

What every candidate of a call shares is computed once per call (the first phase's start: the
state's feet, their plane and legs), and a plane of the four feet is kept until a foot moves
(a stance phase's end and the next phase's slopes reuse it): the same operations on the same
numbers, so the same bits as computing them per candidate (tests/test_kernel.py; the trials of
issue 12's speed-up were compared bitwise).

Only :func:`objective` (and :func:`tile_max`, one of its grids) is public; its arguments are
plain arrays packed by :class:`KernelProblem` (planning/coupled.py builds one per replan).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numba import njit
from numpy.typing import NDArray

from locoplan.planning.costs import TERMS  # the order of the (P, len(TERMS)) output

GRAVITY = 9.81  # [m/s^2], as planning/cart_table.py


@dataclass(frozen=True)
class KernelProblem:
    """Everything the kernel reads for one replan, as contiguous arrays (see objective())."""

    t_idx: NDArray       # (H,) int64
    dp_idx: NDArray      # (H, 2) int64
    df_idx: NDArray      # (H, 2) int64, -1 for stance
    cop0_idx: NDArray    # (2,) int64, -1: the CoP starts at the state's
    swing: NDArray       # (H,) int64: CCW index of the swing leg, -1 for stance
    edges: NDArray       # (H, 4, 2) int64: support-polygon edges (CCW foot indices)
    support: NDArray     # (H, 4) int64: support feet (CCW indices), -1 padded
    t_nom: NDArray       # (H,) [s] nominal elapsed time at each phase end
    com: NDArray         # (2,) [m]
    vel: NDArray         # (2,) [m/s]
    cop: NDArray         # (2,) [m]
    feet: NDArray        # (4, 3) [m] CCW
    R: NDArray           # (2, 2) heading rotation
    offsets: NDArray     # (4, 2) [m] nominal foot offsets, CCW
    xi_ref: NDArray      # (H, 2) [m]; unused unless use_xi
    fixed: NDArray       # (H, 2) [m]; unused unless use_fixed
    anchors: NDArray     # (H, 2) [m]; unused unless use_anchors
    samples: NDArray     # (K,) CoP sample fractions in [0, 1]
    z: NDArray           # (ny, nx) [m] height map
    zfoot: NDArray       # (ny, nx) [m] the height map dilated by the foot radius (swing paths)
    zleg: NDArray        # (ny, nx) [m] the height map the leg points meet (horizon.leg_ground)
    zleg_tiles: NDArray  # tile_max(zleg): the highest zleg node of each tile (_dip's bound)
    cost: NDArray        # (ny, nx) cost map
    grid: NDArray        # (7,): x0, y0, res, x_max, y_max, hole_below (nan: none), unused
    hips: NDArray        # (4, 6) [m] hips relative to the CoM / the ground less the foot radius,
                         # then HFE lo, hi [rad] and knee sign (horizon.hfe_excess)
    params: NDArray      # (29,) scalars, see _P_* below
    weights: NDArray     # (len(TERMS),)
    flags: NDArray       # (5,) int64: use_xi, use_fixed, use_anchors, rule (0 paper, 1 neutral,
                         # 2 command), lateral_from_path
    hfe_sectors: NDArray | None = None  # (4, 4) range_sectors(hips), filled in when None

    def __post_init__(self) -> None:
        if self.hfe_sectors is None:
            object.__setattr__(self, "hfe_sectors", range_sectors(self.hips))


# indices into params
_P_HNOM, _P_VCMD, _P_VDX, _P_VDY, _P_THR, _P_GAIN, _P_MARGIN, _P_PMIN, _P_PMAX = range(9)
_P_NPH, _P_LATREF, _P_HX, _P_HY, _P_EWX, _P_EWY, _P_VSW, _P_STEP = 9, 10, 11, 12, 13, 14, 15, 16
_P_REACH, _P_HFE, _P_THIGH, _P_SHANK = 17, 18, 19, 20
_P_APEX = 21  # 4 entries: each leg's apex time (horizon.apex_time), CCW
_P_FOOTR, _P_RSHANK, _P_RTHIGH, _P_LEGM = 25, 26, 27, 28
_P_SWCLEAR, _P_SWEXTRA, _P_NOPT, _P_OPT = 29, 30, 31, 32  # horizon.SwingShape; 3 option slots
_P_FOLLOW = 35  # controller.attitude_follow (horizon.stance_frame)
_P_SWTOL = 36  # horizon.SwingShape.noise_sigmas x HeightMap.noise_std [m]
N_PARAMS = 37
OBSTACLE_STEP = 0.005  # [m] as horizon.OBSTACLE_STEP
_NS = 17  # swing speed samples, as horizon.SWING_SAMPLES


def _sample_blend(k: int) -> float:
    s = k / (_NS - 1.0)
    return s * s * s * (10 - 15 * s + 6 * s * s)


_SB = np.array([_sample_blend(k) for k in range(_NS)])
"""The swing's x/y quintic at each sample (a constant table; _blend's arithmetic)."""

TILE = 4
"""Cells per side of a tile of :func:`tile_max` (our choice: 8 cm on a 2 cm map; a bound that
lets a leg point skip its lookup wherever it is this far from a higher node)."""

_SKIP = 1e-9
"""[m] how far a leg point must clear a tile's bound to skip its lookup: far beyond the rounding
of the bilinear blend (~1e-16 m), so a skipped point is one whose dip is negative either way."""


def tile_max(z: NDArray, n: int = TILE) -> NDArray:
    """The highest node of z (ny, nx) [m] in each tile of n x n cells, as a C-contiguous
    read-only grid (ceil((ny - 1) / n), ceil((nx - 1) / n)): tile (ty, tx) spans the nodes
    ty n .. ty n + n and tx n .. tx n + n (one node more than a tile per axis), so that every
    bilinear stencil of _bilinear (nodes ix, ix + 1 with ix = min(int(fx), nx - 2)) lies inside
    tile (iy // n, ix // n). A bilinear blend is a convex combination of its four nodes: it
    never exceeds the tile's value (to the blend's rounding). NaN nodes make their tiles NaN,
    which bound nothing (every comparison with NaN is false)."""
    z = np.asarray(z, dtype=np.float64)
    ny, nx = z.shape
    # per axis: the maximum over each tile's own n nodes (the last group runs to the map's end)
    # and its next tile's first node
    starts = np.arange(0, max(ny - 1, 1), n)
    rows = np.maximum.reduceat(z, starts, axis=0)
    rows[:-1] = np.maximum(rows[:-1], z[starts[1:]])
    starts = np.arange(0, max(nx - 1, 1), n)
    out = np.maximum.reduceat(rows, starts, axis=1)
    out[:, :-1] = np.maximum(out[:, :-1], rows[:, starts[1:]])
    out = np.ascontiguousarray(out)
    out.setflags(write=False)
    return out


@njit(cache=True, inline="always")
def _hfe(u, r, d, l1, l2, hips, lims, f):
    """Leg f's HFE excess and knee for a foot u along and r down the leg's plane, d from the
    HFE: (the arc [m] the knee travels outside the HFE range, thigh x radians
    (horizon.hfe_excess); the knee's (along, down) position [m] in that plane).

    The HFE angle theta is horizon.hfe_angle's, a + sign b with (sin a, cos a) = (-u, r) / d
    and cos b the law of cosines'. Its sine and cosine come from the angle-sum identities (no
    trigonometric call: the same knee to ~1e-16 m), and a thigh inside the range's sector
    (lims[f]: cosine and sine of its two ends, range_sectors) has no excess, so the angle
    itself (an atan2 and an acos, the costliest calls of an evaluation) is computed only for
    a thigh outside it. Exact: with r >= 0, theta lies in (-3 pi / 2, 3 pi / 2), and a range
    inside (-pi / 2, pi / 2) contains no direction of a theta outside it."""
    dd = max(d, 1e-9)
    ca = min(max((l1 * l1 + dd * dd - l2 * l2) / (2.0 * l1 * dd), -1.0), 1.0)
    sign = hips[f, 5]
    if d >= 1e-9:
        sa, cs = -u / dd, r / dd
        sb = sign * math.sqrt(max(1.0 - ca * ca, 0.0))
        st, ct = sa * ca + cs * sb, cs * ca - sa * sb
        if (st * lims[f, 0] - ct * lims[f, 1] >= 0.0
                and lims[f, 3] * ct - lims[f, 2] * st >= 0.0):
            return 0.0, -l1 * st, l1 * ct
    th = math.atan2(-u, r) + sign * math.acos(ca)
    if d < 1e-9:  # the foot at the HFE (degenerate): the angle's own sine and cosine
        st, ct = math.sin(th), math.cos(th)
    return (l1 * (max(hips[f, 3] - th, 0.0) + max(th - hips[f, 4], 0.0)), -l1 * st,
            l1 * ct)


def range_sectors(hips):
    """(4, 4): cosine and sine of each leg's HFE range ends (lo, hi = hips[:, 3:5]) for
    _hfe's sector test; NaN (no shortcut: every comparison with NaN is false) for a leg whose
    range is not inside (-pi / 2, pi / 2), where the test would not be exact."""
    lo, hi = hips[:, 3], hips[:, 4]
    out = np.column_stack([np.cos(lo), np.sin(lo), np.cos(hi), np.sin(hi)])
    ok = (lo > -math.pi / 2) & (hi < math.pi / 2) & (lo <= hi)
    out[~ok] = np.nan
    return np.ascontiguousarray(out)


@njit(cache=True, inline="always")
def _plane(feet, idx):
    """Least-squares plane z = a x + b y through the feet idx (CCW indices, -1: none) of feet
    (4, 3): (its centroid x, y, z, a, b)."""
    m = 0
    mx = 0.0
    my = 0.0
    mz = 0.0
    for k in range(4):
        f = idx[k]
        if f >= 0:
            mx += feet[f, 0]
            my += feet[f, 1]
            mz += feet[f, 2]
            m += 1
    mx /= m
    my /= m
    mz /= m
    sxx = syy = sxy = sxz = syz = 0.0
    for k in range(4):
        f = idx[k]
        if f >= 0:
            ax, ay, az = feet[f, 0] - mx, feet[f, 1] - my, feet[f, 2] - mz
            sxx += ax * ax
            syy += ay * ay
            sxy += ax * ay
            sxz += ax * az
            syz += ay * az
    det = sxx * syy - sxy * sxy + 1e-12
    return mx, my, mz, (syy * sxz - sxy * syz) / det, (sxx * syz - sxy * sxz) / det


_ALL4 = np.arange(4)


@njit(cache=True, inline="always")
def _frame(feet, cx, cy, hdx, hdy, follow):
    """horizon.stance_frame: (ground under (cx, cy) [m], nose-up pitch [rad]) of the plane
    through the four contact points feet (4, 3)."""
    mx, my, mz, a, b = _plane(feet, _ALL4)
    return _ground(mx, my, mz, a, b, cx, cy), follow * math.atan(a * hdx + b * hdy)


@njit(cache=True, inline="always")
def _ground(mx, my, mz, a, b, cx, cy):
    """The plane of _plane's (centroid mx, my, mz, slopes a, b) at (cx, cy) [m] (_frame's)."""
    return mz + a * (cx - mx) + b * (cy - my)


@njit(cache=True, inline="always")
def _trunk_rel(fx, fy, fz, cx, cy, ground, ca, sp, hu, hw, hz, h_com, R):
    """horizon.trunk_relative for one foot: (along, across, up) [m] from its hip in the trunk's
    frame, pitched by an angle of cosine ca and sine sp (computed once per pitch by the
    callers: the legs of a stance share it, and _dip reads it too)."""
    hzc = hz - h_com
    dx, dy = fx - cx, fy - cy
    du = dx * R[0, 0] + dy * R[1, 0] - (hu * ca - hzc * sp)
    dw = dx * R[0, 1] + dy * R[1, 1] - hw
    dz = fz - (ground + h_com + hu * sp + hzc * ca)
    return du * ca + dz * sp, dw, dz * ca - du * sp


@njit(cache=True, inline="always")
def _leg(fx, fy, fz, cx, cy, ground, cp, sp, hips, lims, f, h_com, hfe, l1, l2, R):
    """One leg's inverse kinematics, as every check of a leg starts: foot (fx, fy, fz) against
    hip f of the trunk at (cx, cy), h_com over ground, pitched by an angle of cosine cp and sine
    sp. Returns (u, r, rho, dz) as _dip reads them (_trunk_rel's along and up, r down the
    leg's plane from the HFE, rho from the HAA axis), d the HFE-to-foot distance
    (horizon.leg_stretch) and _hfe's (HFE excess, knee along, knee down)."""
    u, w, dz = _trunk_rel(fx, fy, fz, cx, cy, ground, cp, sp, hips[f, 0], hips[f, 1],
                          hips[f, 2], h_com, R)
    rho = math.sqrt(w * w + dz * dz)
    r = max(rho - hfe, 0.0)
    d = math.sqrt(u * u + r * r)
    ex, uk, rk = _hfe(u, r, d, l1, l2, hips, lims, f)
    return u, r, rho, dz, d, ex, uk, rk


@njit(cache=True, inline="always")
def _dip(fx, fy, fz, u, r, rho, dz, uk, rk, hdx, hdy, cp, sp, z, tiles, x0, y0, res, rs, rt,
         margin):
    """How deep [m] the leg's sample points (horizon.LEG_SAMPLES) dip below their capsule's
    radius plus margin above the terrain z (horizon.leg_clearance), the foot centre at
    (fx, fy, fz), u along and r down the leg's plane from the HFE, rho from the HAA axis, dz
    above the hip in the trunk's frame (_trunk_rel), the knee at (uk, rk) (_hfe), the trunk
    heading (hdx, hdy) and pitched nose up by an angle of cosine cp and sine sp. A point that
    clears its tile's highest node (tiles, tile_max of z) by _SKIP does not dip: its lookup is
    skipped (most of a leg is far above the ground; the lookups were a quarter of an
    evaluation), the same sum."""
    ny, nx = z.shape
    cz = -dz / max(rho, 1e-9)
    e = 0.0
    for k in range(5):  # horizon.LEG_SAMPLES
        if k < 3:
            q = 0.25 * (k + 1)
            up, rp, rad = u + (uk - u) * q, r + (rk - r) * q, rs
        elif k == 3:
            up, rp, rad = uk, rk, rt
        else:
            up, rp, rad = uk * 0.5, rk * 0.5, rt
        du, dv = up - u, (r - rp) * cz
        along = du * cp - dv * sp
        qx, qy = fx + along * hdx, fy + along * hdy
        zq = fz + du * sp + dv * cp
        ix, iy, tx, ty = _stencil(ny, nx, x0, y0, res, qx, qy)
        if tiles[np.uint64(iy // TILE), np.uint64(ix // TILE)] + rad + margin - zq < -_SKIP:
            continue  # the stencil's tile lies below the point: no dip
        dip = _blend_at(z, ix, iy, tx, ty) + rad + margin - zq
        if dip > 0.0:
            e += dip
    return e


@njit(cache=True, inline="always")
def _stance(feet, hips, lims, R, cx, cy, ground, pitch, h_com, reach_max, hfe, l1, l2, dip_on, z,
            tiles, x0, y0, res, footr, rs, rt, margin):
    """(reach, dip) [m] of the four legs on the ground, the trunk at (cx, cy), h_com over
    ground, pitched by pitch: the summed excess over reach_max of their stretch
    (horizon.leg_stretch) plus their HFE angles outside their ranges as the knee's arc
    (horizon.hfe_excess); and (if dip_on, else 0) their summed dip into the terrain (_dip).
    One inverse kinematics a leg for both."""
    e = 0.0
    e_dip = 0.0
    cp, sp = math.cos(pitch), math.sin(pitch)
    for f in range(4):
        u, r, rho, dz, d, ex, uk, rk = _leg(feet[f, 0], feet[f, 1], feet[f, 2], cx, cy, ground,
                                            cp, sp, hips, lims, f, h_com, hfe, l1, l2, R)
        if d > reach_max:
            e += d - reach_max
        e += ex
        if dip_on:
            e_dip += _dip(feet[f, 0], feet[f, 1], feet[f, 2] + footr, u, r, rho, dz, uk, rk,
                          R[0, 0], R[1, 0], cp, sp, z, tiles, x0, y0, res, rs, rt, margin)
    return e, e_dip


@njit(cache=True)
def _swing_checks(lx, ly, lz, fx, fy, fz, apex, sap, x0c, y0c, x1c, y1c, g0, p0, g1, p1,
                  hips, lims, i, R, h_com, hfe, l1, l2, dip_on, z, tiles, x0g, y0g, res, footr, rs,
                  rt, legm, k_step):
    """HorizonModel._swing_checks for one swing of leg i from (lx, ly, lz) to (fx, fy, fz):
    the deepest HFE excess and the deepest leg dip [m] at horizon.SWING_CHECKS, the hip moving
    linearly from CoM (x0c, y0c) to (x1c, y1c), ground and pitch blending from (g0, p0) to
    (g1, p1) with the swing's x/y quintic; at every k_step-th sample from k_step on
    (horizon.SWING_CHECKS for 2, NEXT_CHECKS for 4)."""
    up, down = apex - lz, apex - fz
    hmax = 0.0
    dmax = 0.0
    for k in range(k_step, _NS - 2, k_step):
        sk = k / (_NS - 1.0)
        if sk < sap:
            pz = lz + up * _blend(sk / sap)
        else:
            pz = apex - down * _blend((sk - sap) / (1.0 - sap))
        bh = _SB[k]
        qx = lx + (fx - lx) * bh
        qy = ly + (fy - ly) * bh
        csx, csy = x0c + (x1c - x0c) * sk, y0c + (y1c - y0c) * sk
        gk, pk = g0 + (g1 - g0) * bh, p0 + (p1 - p0) * bh
        cpk, spk = math.cos(pk), math.sin(pk)
        uu, rr, rho, ddz, _, ex, uk, rk = _leg(qx, qy, pz, csx, csy, gk, cpk, spk, hips, lims,
                                               i, h_com, hfe, l1, l2, R)
        hmax = max(hmax, ex)
        if dip_on:
            dmax = max(dmax, _dip(qx, qy, pz + footr, uu, rr, rho, ddz, uk, rk, R[0, 0], R[1, 0],
                                  cpk, spk, z, tiles, x0g, y0g, res, rs, rt, legm))
    return hmax, dmax


@njit(cache=True, inline="always")
def _blend(q):
    return q * q * q * (10 - 15 * q + 6 * q * q)


@njit(cache=True, inline="always")
def _required_apex(g, z0, z1, sa, clear, near, tol):
    """horizon._required_apex for one swing: g (_NS,) the path's ground, ends unused; near the
    fraction of the step that is the foot's own footprint at either end; tol [m] the map's noise
    tolerance."""
    best = -math.inf
    for k in range(1, _NS - 1):
        si = k / (_NS - 1.0)
        b = _SB[k]
        rising = si < sa
        zref = z0 if rising else z1
        away = b >= near if rising else 1.0 - b >= near
        if away and g[k] > zref + (OBSTACLE_STEP + tol):  # the blend only at an obstacle
            need = g[k] + clear
            if rising:
                q = _blend(min(si / sa, 1.0))
                r = zref + (need - zref) / max(q, 1e-9)
            else:
                q = _blend(min(max((si - sa) / (1.0 - sa), 0.0), 1.0))
                r = (need - zref * q) / max(1.0 - q, 1e-9)
            best = max(best, r)
    return best


@njit(cache=True, inline="always")
def _swing_shape(lx, ly, z0, fx, fy, z1, zf, x0, y0, res, step_h, s_def, params, g):
    """horizon.swing_shape for one swing over the dilated map zf: (apex [m], apex time);
    g (_NS,) a work buffer."""
    dx, dy = fx - lx, fy - ly
    tol = params[_P_SWTOL]
    gmax = -math.inf
    for k in range(1, _NS - 1):
        b = _SB[k]
        gk = _bilinear(zf, x0, y0, res, lx + dx * b, ly + dy * b)
        g[k] = gk
        gmax = max(gmax, gk)
    apex0 = max(max(z0, z1), gmax - tol) + step_h
    clear = params[_P_SWCLEAR]
    near = 2.0 * params[_P_FOOTR] / max(math.sqrt(dx * dx + dy * dy), 1e-9)
    req = _required_apex(g, z0, z1, s_def, clear, near, tol)
    if req <= apex0:
        return apex0, s_def
    best, best_s = req, s_def
    for o in range(int(params[_P_NOPT])):
        sa = params[_P_OPT + o]
        r = _required_apex(g, z0, z1, sa, clear, near, tol)
        if r < best - 1e-12:
            best, best_s = r, sa
    return min(max(best, apex0), apex0 + params[_P_SWEXTRA]), best_s


@njit(cache=True, inline="always")
def _stencil(ny, nx, x0, y0, res, x, y):
    """The bilinear stencil of (x, y) [m] on an (ny, nx) grid with origin (x0, y0) and
    spacing res, clamped to the grid: its lower nodes (ix, iy) and the weights (tx, ty)."""
    fx = min(max((x - x0) / res, 0.0), nx - 1.0)
    fy = min(max((y - y0) / res, 0.0), ny - 1.0)
    ix = min(int(fx), nx - 2)
    iy = min(int(fy), ny - 2)
    return ix, iy, fx - ix, fy - iy


@njit(cache=True, inline="always")
def _blend_at(g, ix, iy, tx, ty):
    """g bilinearly blended on the stencil of :func:`_stencil`."""
    # unsigned indices (>= 0 by the clamps): no negative-index wraparound per access
    jx, jy, one = np.uint64(ix), np.uint64(iy), np.uint64(1)
    return ((g[jy, jx] * (1 - tx) + g[jy, jx + one] * tx) * (1 - ty)
            + (g[jy + one, jx] * (1 - tx) + g[jy + one, jx + one] * tx) * ty)


@njit(cache=True, inline="always")
def _bilinear(g, x0, y0, res, x, y):
    ny, nx = g.shape
    ix, iy, tx, ty = _stencil(ny, nx, x0, y0, res, x, y)
    return _blend_at(g, ix, iy, tx, ty)


@njit(cache=True, inline="always")
def _edge_distance(feet, e, px, py):
    """Signed distance of (px, py) to the polygon of edges e (4, 2) over feet (4, 3)."""
    best = 1e300
    for k in range(4):
        sx, sy = feet[e[k, 0], 0], feet[e[k, 0], 1]
        dx, dy = feet[e[k, 1], 0] - sx, feet[e[k, 1], 1] - sy
        nx, ny = -dy, dx
        norm = math.sqrt(nx * nx + ny * ny) + 1e-12
        nx, ny = nx / norm, ny / norm
        d = px * nx + py * ny - (nx * sx + ny * sy)
        best = min(best, d)
    return best


@njit(cache=True, inline="always")
def _next_swing(i, feet, fx, fy, fz, cx, cy, lead_l, Tj, lmx, lmy, lmz, la, lb, p_land, z, zfoot,
                zleg, ztiles, grid, hips, lims, params, R, gbuf):
    """horizon.HorizonModel._next_swing for leg i landed at (fx, fy, fz) (its entry of feet
    (4, 3)), the CoM at (cx, cy) at its landing, the landed feet's plane (lmx .. lb, pitch
    p_land): after lead_l [m] of stance at the commanded speed, its next swing of Tj [s] one
    stride on. Returns (the swing's deepest HFE excess plus its deepest dip, the HFE excess at
    that lift-off, the leg's dip there) [m], summed by the caller in this order. feet is
    restored; gbuf (_NS,) is a work buffer."""
    x0g, y0g, res, xmax, ymax, hole_below = grid[0], grid[1], grid[2], grid[3], grid[4], grid[5]
    h_nom, v_cmd, step_h = params[_P_HNOM], params[_P_VCMD], params[_P_STEP]
    hfe, l1, l2 = params[_P_HFE], params[_P_THIGH], params[_P_SHANK]
    footr, rs, rt, legm = params[_P_FOOTR], params[_P_RSHANK], params[_P_RTHIGH], params[_P_LEGM]
    hdx, hdy = R[0, 0], R[1, 0]
    adv = lead_l + v_cmd * Tj
    nx_, ny_ = fx + adv * hdx, fy + adv * hdy
    nz_ = _bilinear(z, x0g, y0g, res, nx_, ny_)
    if (not math.isnan(hole_below) and nz_ < hole_below) or not (
            x0g - 1e-9 <= nx_ <= xmax + 1e-9 and y0g - 1e-9 <= ny_ <= ymax + 1e-9):
        nz_ = fz
    apex2, sap2 = _swing_shape(fx, fy, fz, nx_, ny_, nz_, zfoot, x0g, y0g, res, step_h,
                               params[_P_APEX + i], params, gbuf)
    clx, cly = cx + lead_l * hdx, cy + lead_l * hdy
    cdx, cdy = clx + v_cmd * Tj * hdx, cly + v_cmd * Tj * hdy
    g_l, p_l = _ground(lmx, lmy, lmz, la, lb, clx, cly), p_land  # the same feet
    feet[i, 0], feet[i, 1], feet[i, 2] = nx_, ny_, nz_
    g_d, p_d = _frame(feet, cdx, cdy, hdx, hdy, params[_P_FOLLOW])
    feet[i, 0], feet[i, 1], feet[i, 2] = fx, fy, fz
    h2, d2 = _swing_checks(fx, fy, fz, nx_, ny_, nz_, apex2, sap2, clx, cly, cdx, cdy, g_l, p_l,
                           g_d, p_d, hips, lims, i, R, h_nom, hfe, l1, l2, True, zleg, ztiles,
                           x0g, y0g, res, footr, rs, rt, legm, 4)
    # the leg at that lift-off
    cpl, spl = math.cos(p_l), math.sin(p_l)
    uu, rr, rho, ddz, _, ex, uk, rk = _leg(fx, fy, fz, clx, cly, g_l, cpl, spl, hips, lims, i,
                                           h_nom, hfe, l1, l2, R)
    return h2 + d2, ex, _dip(fx, fy, fz + footr, uu, rr, rho, ddz, uk, rk, hdx, hdy, cpl, spl,
                             zleg, ztiles, x0g, y0g, res, rs, rt, legm)


@njit(cache=True)
def _objective(U, excess, t_idx, dp_idx, df_idx, cop0_idx, swing, edges, support, t_nom, com,
               vel, cop, feet0, R, offsets, xi_ref, fixed, anchors, samples, z, zfoot, zleg,
               ztiles, cmap, grid, hips, lims, params, weights, flags, out):
    P = U.shape[0]
    H = t_idx.shape[0]
    K = samples.shape[0]
    x0g, y0g, res, xmax, ymax, hole_below = grid[0], grid[1], grid[2], grid[3], grid[4], grid[5]
    has_hole = not math.isnan(hole_below)
    h_nom, v_cmd = params[_P_HNOM], params[_P_VCMD]
    vdx, vdy = params[_P_VDX], params[_P_VDY]
    thr, gain, margin = params[_P_THR], params[_P_GAIN], params[_P_MARGIN]
    pmin, pmax, nph, lat_ref = params[_P_PMIN], params[_P_PMAX], params[_P_NPH], params[_P_LATREF]
    hx, hy = params[_P_HX], params[_P_HY]
    ewx, ewy = params[_P_EWX], params[_P_EWY]
    v_swing, step_h, reach_max = params[_P_VSW], params[_P_STEP], params[_P_REACH]
    hfe, l1, l2 = params[_P_HFE], params[_P_THIGH], params[_P_SHANK]
    footr, rs, rt, legm = params[_P_FOOTR], params[_P_RSHANK], params[_P_RTHIGH], params[_P_LEGM]
    follow = params[_P_FOLLOW]
    dip_on = weights[13] != 0.0  # the clearance term costs ~a third of an evaluation: skip at 0
    next_on = weights[14] != 0.0  # the next-swing term too
    use_xi, use_fixed, use_anchors = flags[0] == 1, flags[1] == 1, flags[2] == 1
    neutral, lat_path = flags[3] >= 1, flags[4] == 1
    hdx, hdy = R[0, 0], R[1, 0]  # heading
    ldx, ldy = R[0, 1], R[1, 1]  # lateral
    feet = np.empty((4, 3))
    T = np.empty(H)
    gbuf = np.empty(_NS)
    # the first phase's start is every candidate's (the state's feet and CoM): computed once
    m0x, m0y, m0z, a0, b0 = _plane(feet0, _ALL4)
    g_s0, p_s0 = _ground(m0x, m0y, m0z, a0, b0, com[0], com[1]), follow * math.atan(
        a0 * hdx + b0 * hdy)  # _frame's
    sa0 = sb0 = r_end0 = d_end0 = 0.0
    if H > 0:
        _, _, _, sa0, sb0 = _plane(feet0, support[0])
        r_end0, d_end0 = _stance(feet0, hips, lims, R, com[0], com[1], g_s0, p_s0, h_nom, reach_max,
                                 hfe, l1, l2, dip_on, zleg, ztiles, x0g, y0g, res, footr, rs, rt,
                                 legm)
    full = np.empty(H, np.bool_)  # four-leg support, in _ALL4's order: its plane is _frame's
    for j in range(H):
        full[j] = support[j, 0] == 0 and support[j, 1] == 1 and support[j, 2] == 2 and \
            support[j, 3] == 3
    for c in range(P):
        # the plane through the current four feet (_plane(feet, _ALL4)), kept from where the
        # feet last changed: a stance phase and the phase after a landing reuse it
        lmx, lmy, lmz, la, lb = m0x, m0y, m0z, a0, b0
        for i in range(4):
            for k in range(3):
                feet[i, k] = feet0[i, k]
        sumT = 0.0
        for j in range(H):
            T[j] = U[c, t_idx[j]]
            sumT += T[j]
        meanT = sumT / H
        x, y = com[0], com[1]
        vx, vy = vel[0], vel[1]
        px, py = cop[0], cop[1]
        if cop0_idx[0] >= 0:
            px += U[c, cop0_idx[0]]
            py += U[c, cop0_idx[1]]
        e_energy = 0.0
        e_terrain = 0.0
        e_holes = 0.0
        e_stab = 0.0
        e_pend = 0.0
        e_region = 0.0
        e_reach = 0.0
        e_swing = 0.0
        e_clear = 0.0
        e_next = 0.0
        sum_travel = 0.0
        sum_t = 0.0
        t_acc = 0.0
        w = 1.0
        g_s = p_s = r_end = d_end = 0.0
        for j in range(H):
            Tj = T[j]
            # plane through the support feet -> pendulum height and omega
            if j == 0:  # the trunk at the phase start (later: the previous phase's end)
                sa, sb = sa0, sb0
                g_s, p_s, r_end, d_end = g_s0, p_s0, r_end0, d_end0
            elif full[j]:
                sa, sb = la, lb
            else:
                _, _, _, sa, sb = _plane(feet, support[j])  # the slopes: the CoP lies on it
            e_reach += r_end
            e_clear += d_end
            dx0, dy0 = x - px, y - py
            h0 = h_nom + sa * dx0 + sb * dy0
            hc = min(max(h0, 0.5 * h_nom), 1.5 * h_nom)
            w = math.sqrt(GRAVITY / hc)
            wT = w * Tj
            e = math.exp(wT)
            if use_xi:
                tx_ = xi_ref[j, 0] + U[c, dp_idx[j, 0]]
                ty_ = xi_ref[j, 1] + U[c, dp_idx[j, 1]]
                xix, xiy = x + vx / w, y + vy / w
                dpx = (tx_ - px - (xix - px) * e) * wT / (wT + 1 - e)
                dpy = (ty_ - py - (xiy - py) * e) * wT / (wT + 1 - e)
            else:
                dpx, dpy = U[c, dp_idx[j, 0]], U[c, dp_idx[j, 1]]
            # cart-table phase end (paper.md section 1)
            ei = 1.0 / e
            b1x = 0.5 * dx0 + (vx * Tj - dpx) / (2.0 * wT)
            b2x = 0.5 * dx0 - (vx * Tj - dpx) / (2.0 * wT)
            b1y = 0.5 * dy0 + (vy * Tj - dpy) / (2.0 * wT)
            b2y = 0.5 * dy0 - (vy * Tj - dpy) / (2.0 * wT)
            xe = b1x * e + b2x * ei + px + dpx
            ye = b1y * e + b2y * ei + py + dpy
            vxe = w * (b1x * e - b2x * ei) + dpx / Tj
            vye = w * (b1y * e - b2y * ei) + dpy / Tj
            w4 = w ** 4
            ep2 = math.expm1(2 * wT)
            em2 = math.expm1(-2 * wT)
            e_energy += ewx * w4 * (b1x * b1x * ep2 / (2 * w) - b2x * b2x * em2 / (2 * w)
                                    + 2 * b1x * b2x * Tj)
            e_energy += ewy * w4 * (b1y * b1y * ep2 / (2 * w) - b2y * b2y * em2 / (2 * w)
                                    + 2 * b1y * b2y * Tj)
            # stability: CoP samples against this phase's support polygon (feet at its start)
            for k in range(K):
                s = samples[k]
                d = _edge_distance(feet, edges[j], px + s * dpx, py + s * dpy)
                if margin - d > 0:
                    e_stab += margin - d
            # pendulum length at both ends (slope of this phase's plane)
            pxe, pye = px + dpx, py + dpy
            he = h_nom + sa * (xe - pxe) + sb * (ye - pye)
            for L in (math.sqrt(dx0 * dx0 + dy0 * dy0 + h0 * h0),
                      math.sqrt((xe - pxe) ** 2 + (ye - pye) ** 2 + he * he)):
                if L > pmax:
                    e_pend += L - pmax
                if L < pmin:
                    e_pend += pmin - L
            # the swing foot lands
            i = swing[j]
            if i >= 0:
                rx = xe + R[0, 0] * offsets[i, 0] + R[0, 1] * offsets[i, 1]
                ry = ye + R[1, 0] * offsets[i, 0] + R[1, 1] * offsets[i, 1]
                if neutral:
                    sp = v_cmd if flags[3] == 2 else vxe * hdx + vye * hdy
                    lead = 0.5 * sp * (meanT * nph - Tj)
                    rx += lead * hdx
                    ry += lead * hdy
                if lat_path:
                    off = xe * ldx + ye * ldy - lat_ref * ldy
                    rx -= off * ldx
                    ry -= off * ldy
                dfx, dfy = U[c, df_idx[j, 0]], U[c, df_idx[j, 1]]
                if use_fixed:
                    fx, fy = fixed[j, 0], fixed[j, 1]
                elif use_anchors:
                    fx = anchors[j, 0] + R[0, 0] * dfx + R[0, 1] * dfy
                    fy = anchors[j, 1] + R[1, 0] * dfx + R[1, 1] * dfy
                else:
                    fx = rx + R[0, 0] * dfx + R[0, 1] * dfy
                    fy = ry + R[1, 0] * dfx + R[1, 1] * dfy
                qx = abs((fx - rx) * R[0, 0] + (fy - ry) * R[1, 0])
                qy = abs((fx - rx) * R[0, 1] + (fy - ry) * R[1, 1])
                ox, oy = max(qx - hx, 0.0), max(qy - hy, 0.0)
                e_region += math.sqrt(ox * ox + oy * oy)
                fz = _bilinear(z, x0g, y0g, res, fx, fy)
                hole = (has_hole and fz < hole_below) or not (
                    x0g - 1e-9 <= fx <= xmax + 1e-9 and y0g - 1e-9 <= fy <= ymax + 1e-9)
                tc = 1.0 if hole else _bilinear(cmap, x0g, y0g, res, fx, fy)
                over = max(tc - thr, 0.0) / max(1.0 - thr, 1e-9)
                e_terrain += tc + gain * over * over
                if hole:
                    e_holes += 1.0
                apex, sap = _swing_shape(feet[i, 0], feet[i, 1], feet[i, 2], fx, fy, fz, zfoot,
                                         x0g, y0g, res, step_h, params[_P_APEX + i], params,
                                         gbuf)
                up, down = apex - feet[i, 2], apex - fz
                dxy = math.sqrt((fx - feet[i, 0]) ** 2 + (fy - feet[i, 1]) ** 2)
                vpk2 = 0.0
                hmax = 0.0
                dmax = 0.0
                for k in range(_NS):
                    sk = k / (_NS - 1.0)
                    if sk < sap:
                        kk = 1.0 / sap
                        s2 = sk * kk
                        dz = up
                    else:
                        kk = 1.0 / (1.0 - sap)
                        s2 = (sk - sap) * kk
                        dz = down
                    vh = dxy * 30.0 * sk * sk * (1 - sk) ** 2
                    vz = dz * 30.0 * s2 * s2 * (1 - s2) ** 2 * kk
                    vpk2 = max(vpk2, vh * vh + vz * vz)
                lx, ly, lz = feet[i, 0], feet[i, 1], feet[i, 2]
                feet[i, 0], feet[i, 1], feet[i, 2] = fx, fy, fz
                # the landed feet's plane (_frame's), kept for the next swing's lift-off below
                lmx, lmy, lmz, la, lb = _plane(feet, _ALL4)
                g_e, p_e = _ground(lmx, lmy, lmz, la, lb, xe, ye), follow * math.atan(
                    la * hdx + lb * hdy)
                hmax, dmax = _swing_checks(lx, ly, lz, fx, fy, fz, apex, sap, x, y, xe, ye, g_s,
                                           p_s, g_e, p_e, hips, lims, i, R, h_nom, hfe, l1, l2,
                                           dip_on, zleg, ztiles, x0g, y0g, res, footr, rs, rt,
                                           legm, 2)
                if next_on:
                    # the leg's next swing, one stride on at the commanded speed
                    # (horizon.HorizonModel._next_swing)
                    hd, ex, dp0 = _next_swing(i, feet, fx, fy, fz, xe, ye,
                                              v_cmd * (meanT * nph - Tj), Tj, lmx, lmy, lmz,
                                              la, lb, p_e, z, zfoot, zleg, ztiles, grid, hips,
                                              lims, params, R, gbuf)
                    e_next += hd
                    e_next += ex
                    e_next += dp0
                e_reach += hmax
                e_clear += dmax
                vpk = math.sqrt(vpk2) / Tj  # sqrt is monotonic: the largest speed's root
                if vpk > v_swing:
                    e_swing += vpk - v_swing
            else:  # the feet of the phase start: their plane and pitch (_frame's)
                g_e, p_e = _ground(lmx, lmy, lmz, la, lb, xe, ye), p_s
            r_end, d_end = _stance(feet, hips, lims, R, xe, ye, g_e, p_e, h_nom, reach_max, hfe, l1,
                                   l2, dip_on, zleg, ztiles, x0g, y0g, res, footr, rs, rt, legm)
            e_reach += r_end
            if dip_on:
                e_clear += d_end
            g_s, p_s = g_e, p_e
            t_acc += Tj
            sum_t += t_acc - t_nom[j]
            sum_travel += ((xe - com[0]) * hdx + (ye - com[1]) * hdy) - v_cmd * t_nom[j]
            x, y, vx, vy, px, py = xe, ye, vxe, vye, pxe, pye
        # terminal DCM in the final support polygon
        xix, xiy = x + vx / w, y + vy / w
        best = 1e300
        for k in range(4):
            sx, sy = feet[k, 0], feet[k, 1]
            dx, dy = feet[(k + 1) % 4, 0] - sx, feet[(k + 1) % 4, 1] - sy
            nx, ny = -dy, dx
            norm = math.sqrt(nx * nx + ny * ny) + 1e-12
            d = (xix * nx + xiy * ny - (nx * sx + ny * sy)) / norm
            best = min(best, d)
        vmx, vmy = (x - com[0]) / sumT - vdx, (y - com[1]) / sumT - vdy
        out[c, 0] = sum_t * sum_t
        out[c, 1] = sum_travel * sum_travel
        out[c, 2] = vmx * vmx + vmy * vmy
        out[c, 3] = e_energy
        out[c, 4] = e_terrain
        out[c, 5] = e_holes
        out[c, 6] = e_stab
        out[c, 7] = e_pend
        out[c, 8] = max(margin - best, 0.0)
        out[c, 9] = e_region
        out[c, 10] = e_reach
        out[c, 11] = e_swing
        out[c, 12] = excess[c]
        out[c, 13] = e_clear
        out[c, 14] = e_next


@njit(cache=True)
def _foothold_checks(i, cells, com, feet0, T, stance_time, R, z, zfoot, zleg, ztiles, grid, hips,
                     lims, params, dip, nxt):
    """horizon.HorizonModel.foothold_checks, cell by cell: leg i landing on each contact point
    cells (G, 3), the CoM at com (2,), the other feet as in feet0 (4, 3) (CCW); its dip into the
    terrain there (dip (G,)) and its next swing's HFE excess plus dip (nxt (G,)), from the same
    helpers as the objective's 'clearance' and 'next_swing' terms."""
    x0g, y0g, res = grid[0], grid[1], grid[2]
    h_nom, hfe, l1, l2 = params[_P_HNOM], params[_P_HFE], params[_P_THIGH], params[_P_SHANK]
    footr, rs, rt, legm = params[_P_FOOTR], params[_P_RSHANK], params[_P_RTHIGH], params[_P_LEGM]
    follow = params[_P_FOLLOW]
    hdx, hdy = R[0, 0], R[1, 0]
    feet = feet0.copy()
    gbuf = np.empty(_NS)
    lead_l = params[_P_VCMD] * stance_time
    for g in range(cells.shape[0]):
        fx, fy, fz = cells[g, 0], cells[g, 1], cells[g, 2]
        feet[i, 0], feet[i, 1], feet[i, 2] = fx, fy, fz
        # the leg landed, the trunk on the four feet's plane (stance_frame)
        mx, my, mz, a, b = _plane(feet, _ALL4)
        ground, pitch = _ground(mx, my, mz, a, b, com[0], com[1]), follow * math.atan(
            a * hdx + b * hdy)
        cp, sp = math.cos(pitch), math.sin(pitch)
        u, r, rho, dz, _, _, uk, rk = _leg(fx, fy, fz, com[0], com[1], ground, cp, sp, hips,
                                           lims, i, h_nom, hfe, l1, l2, R)
        dip[g] = _dip(fx, fy, fz + footr, u, r, rho, dz, uk, rk, hdx, hdy, cp, sp, zleg,
                      ztiles, x0g, y0g, res, rs, rt, legm)
        # its next swing, one stride on at the commanded speed (HorizonModel._next_swing)
        hd, ex, dp0 = _next_swing(i, feet, fx, fy, fz, com[0], com[1], lead_l, T, mx, my, mz, a,
                                  b, pitch, z, zfoot, zleg, ztiles, grid, hips, lims, params, R,
                                  gbuf)
        nxt[g] = hd + ex + dp0
        feet[i, 0], feet[i, 1], feet[i, 2] = feet0[i, 0], feet0[i, 1], feet0[i, 2]


def foothold_checks(i: int, cells: NDArray, com: NDArray, feet: NDArray, T: float,
                    stance_time: float, R: NDArray, grids: tuple[NDArray, ...], grid: NDArray,
                    hips: NDArray, lims: NDArray, params: NDArray) -> tuple[NDArray, NDArray]:
    """Compiled :meth:`HorizonModel.foothold_checks
    <locoplan.planning.horizon.HorizonModel.foothold_checks>` (the initial guess's foothold
    search, most of a replan's time in numpy): (dip, next swing) (G,) [m] of leg i (CCW index)
    landing on each contact point cells (G, 3) [m]. grids: (z, zfoot, zleg, cost, zleg tiles)
    as CoupledPlanner.kernel_grids; grid, hips, params as in a KernelProblem (the state's
    entries of params are not read), lims its hfe_sectors (range_sectors(hips))."""
    cells = np.ascontiguousarray(cells, dtype=np.float64)
    dip, nxt = np.empty(len(cells)), np.empty(len(cells))
    z, zfoot, zleg, _cost, tiles = grids
    _foothold_checks(int(i), cells, np.ascontiguousarray(com, dtype=np.float64),
                     np.ascontiguousarray(feet, dtype=np.float64), float(T), float(stance_time),
                     np.ascontiguousarray(R, dtype=np.float64), z, zfoot, zleg, tiles, grid,
                     hips, lims, params, dip, nxt)
    return dip, nxt


def warm_problem(horizon: int = 6) -> KernelProblem:
    """A small problem of KernelProblem's exact argument types (the planner's: int64 indices,
    C-contiguous float64 arrays), so that one :func:`objective` call on it loads the compiled
    kernel from numba's on-disk cache, as a real replan's first call would, without building a
    scenario (the sweep's fork server: experiment/warm.py). All phases are four-leg stances on
    flat ground, which visits no swing code but loads the whole compiled module."""
    H = horizon
    i64 = np.int64
    z = np.zeros((8, 8))
    z.setflags(write=False)  # as CoupledPlanner.kernel_problem passes the map grids
    feet = np.array([[0.37, 0.32, 0.0], [-0.37, 0.32, 0.0], [-0.37, -0.32, 0.0],
                     [0.37, -0.32, 0.0]])
    edges = np.tile(np.array([[0, 1], [1, 2], [2, 3], [3, 0]], dtype=i64), (H, 1, 1))
    params = np.zeros(N_PARAMS)
    params[_P_HNOM], params[_P_PMIN], params[_P_PMAX], params[_P_NPH] = 0.55, 0.4, 0.7, H
    params[_P_THIGH] = params[_P_SHANK] = 0.35
    params[_P_APEX:_P_APEX + 4] = 0.5
    return KernelProblem(
        t_idx=np.zeros(H, dtype=i64), dp_idx=np.ones((H, 2), dtype=i64),
        df_idx=np.zeros((H, 2), dtype=i64), cop0_idx=np.array([-1, -1], dtype=i64),
        swing=np.full(H, -1, dtype=i64), edges=edges,
        support=np.tile(np.arange(4, dtype=i64), (H, 1)), t_nom=np.cumsum(np.full(H, 0.3)),
        com=np.zeros(2), vel=np.zeros(2), cop=np.zeros(2), feet=feet, R=np.eye(2),
        offsets=np.ascontiguousarray(feet[:, :2]), xi_ref=np.full((H, 2), np.nan),
        fixed=np.full((H, 2), np.nan), anchors=np.full((H, 2), np.nan),
        samples=np.array([0.0, 0.5, 1.0]), z=z, zfoot=z, zleg=z, zleg_tiles=tile_max(z),
        cost=z,
        grid=np.array([-1.0, -1.0, 0.3, 1.1, 1.1, np.nan, 0.0]),
        hips=np.zeros((4, 6)), params=params, weights=np.ones(len(TERMS)),
        flags=np.zeros(5, dtype=i64))


def objective(U: NDArray, excess: NDArray, kp: KernelProblem) -> tuple[NDArray, NDArray]:
    """Weighted total (P,) and unweighted terms (P, len(TERMS)) of parameter vectors U (P, n)
    [physical units] with box excess (P,) [scaled units]."""
    U = np.ascontiguousarray(U, dtype=np.float64)
    out = np.empty((len(U), len(TERMS)))
    _objective(U, np.ascontiguousarray(excess, dtype=np.float64), kp.t_idx, kp.dp_idx,
               kp.df_idx, kp.cop0_idx, kp.swing, kp.edges, kp.support, kp.t_nom, kp.com,
               kp.vel, kp.cop, kp.feet, kp.R, kp.offsets, kp.xi_ref, kp.fixed, kp.anchors,
               kp.samples, kp.z, kp.zfoot, kp.zleg, kp.zleg_tiles, kp.cost, kp.grid,
               kp.hips, kp.hfe_sectors, kp.params, kp.weights, kp.flags, out)
    return out @ kp.weights, out
