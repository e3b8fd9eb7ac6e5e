"""Support polygons: ordering, edge lines, shrinking by a margin, intersection, plane fit.

Polygons are (n, 2) arrays of counter-clockwise vertices [m]. Edge lines are (n, 3) arrays
l = (a, b, c) with (a, b) the unit inward normal, so that l . [p; 1] >= 0 inside (paper.md
section 4: l(F)^T [p; 1] > 0).
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

# The polygon helpers run on lists of Python floats: the same IEEE arithmetic, in the same
# order, as numpy's vectorized formulas on these 3 to 8 vertices (the same bits,
# tests/test_costs.py), without numpy's per-call overhead (the initial guess builds ~24 safe
# polygons a replan).

def _points(points) -> list[list[float]]:
    return np.asarray(points, dtype=float)[:, :2].tolist()


def _array(pts: list) -> NDArray:
    return np.array(pts, dtype=float).reshape(-1, 2)


def _np_sum(v: list[float]) -> float:
    """numpy's sum of a 1-D float64 array of at most 128 numbers (its pairwise summation's
    block: in order from 0 below 8 numbers, else 8 running sums combined pairwise, then the
    rest in order); a polygon here has at most 8 vertices."""
    n = len(v)
    if n < 8:
        r = 0.0
        for x in v:
            r += x
        return r
    acc = v[:8]
    i = 8
    while i + 8 <= n:
        for j in range(8):
            acc[j] += v[i + j]
        i += 8
    r = ((acc[0] + acc[1]) + (acc[2] + acc[3])) + ((acc[4] + acc[5]) + (acc[6] + acc[7]))
    for x in v[i:]:
        r += x
    return r


def _ccw(pts: list[list[float]]) -> list[list[float]]:
    n = len(pts)
    cx = sum(p[0] for p in pts) / n  # numpy's mean over the points: summed in order
    cy = sum(p[1] for p in pts) / n
    ang = [math.atan2(p[1] - cy, p[0] - cx) for p in pts]
    return [pts[k] for k in sorted(range(n), key=ang.__getitem__)]


def ccw(points: NDArray) -> NDArray:
    """Order 2-D points counter-clockwise around their centroid (convex position assumed)."""
    return _array(_ccw(_points(points)))


def _lines(pts: list[list[float]]) -> list[tuple[float, float, float]]:
    # numpy's arithmetic in its order (the norm of (-dy, dx) is sqrt(dy * dy + dx * dx), then
    # +1e-12)
    out = []
    for k, (px, py) in enumerate(pts):
        qx, qy = pts[(k + 1) % len(pts)]
        dx, dy = qx - px, qy - py
        norm = math.sqrt(dy * dy + dx * dx) + 1e-12
        nx, ny = -dy / norm, dx / norm
        out.append((nx, ny, -(nx * px + ny * py)))
    return out


def edge_lines(poly: NDArray) -> NDArray:
    """(n, 3) normalized edge lines of a ccw polygon; positive inside."""
    return np.array(_lines(np.asarray(poly, dtype=float).tolist()), dtype=float).reshape(-1, 3)


def signed_distance(lines: NDArray, pts: NDArray) -> NDArray:
    """Smallest edge distance [m] of points (..., 2) to a polygon given by its lines (n, 3).

    Positive inside, negative outside (by the most violated edge).
    """
    pts = np.asarray(pts, dtype=float)
    d = pts[..., None, 0] * lines[:, 0] + pts[..., None, 1] * lines[:, 1] + lines[:, 2]
    return d.min(axis=-1)


def _clip(subject: list, clipper: list) -> list:
    out = subject
    for a, b, c in _lines(clipper):
        out = _halfplane(out, a, b, c)
    return out


def clip(subject: NDArray, clipper: NDArray) -> NDArray:
    """Intersection of two convex ccw polygons (Sutherland-Hodgman); (k, 2), maybe empty."""
    return _array(_clip(np.asarray(subject, dtype=float).tolist(),
                        np.asarray(clipper, dtype=float).tolist()))


def _shrink(pts: list, margin: float) -> list:
    out = pts
    for a, b, c in _lines(pts):
        out = _halfplane(out, a, b, c - margin)
    return out


def shrink(poly: NDArray, margin: float) -> NDArray:
    """The convex polygon with every edge moved inward by margin [m] (empty if it vanishes)."""
    return _array(_shrink(np.asarray(poly, dtype=float).tolist(), float(margin)))


def _halfplane(pts: list, a: float, b: float, c: float) -> list:
    if len(pts) == 0:
        return pts
    res = []
    sx, sy = pts[-1]
    ds = a * sx + b * sy + c
    for ex, ey in pts:
        de = a * ex + b * ey + c
        if de >= 0:
            if ds < 0:
                res.append((sx + (ex - sx) * ds / (ds - de), sy + (ey - sy) * ds / (ds - de)))
            res.append((ex, ey))
        elif ds >= 0:
            res.append((sx + (ex - sx) * ds / (ds - de), sy + (ey - sy) * ds / (ds - de)))
        sx, sy, ds = ex, ey, de
    return _dedupe_list(res)


def _dedupe_list(pts: list, tol: float = 1e-9) -> list:
    """Drop vertices that repeat their predecessor (cyclically)."""
    if len(pts) < 2:
        return pts
    return [(x, y) for k, (x, y) in enumerate(pts)
            if math.sqrt((x - pts[k - 1][0]) ** 2 + (y - pts[k - 1][1]) ** 2) > tol]


def _centroid(pts: list) -> NDArray:
    n = len(pts)
    if n == 0:
        return np.full(2, np.nan)  # (numpy's mean of nothing)
    if n >= 3:
        nxt = pts[1:] + pts[:1]
        cr = [p[0] * q[1] - q[0] * p[1] for p, q in zip(pts, nxt, strict=True)]
        area = _np_sum(cr) / 2
        if abs(area) >= 1e-12:
            trip = list(zip(pts, nxt, cr, strict=True))
            return np.array([_np_sum([(p[0] + q[0]) * c for p, q, c in trip]),
                             _np_sum([(p[1] + q[1]) * c for p, q, c in trip])]) / (6 * area)
    return np.array([sum(p[0] for p in pts) / n, sum(p[1] for p in pts) / n])


def centroid(poly: NDArray) -> NDArray:
    """Area centroid [m] of a polygon (vertex mean if degenerate)."""
    return _centroid(np.asarray(poly, dtype=float).tolist())


def project_inside(poly: NDArray, pt: NDArray) -> NDArray:
    """The point of a convex polygon nearest to pt (pt itself if inside)."""
    pt = np.asarray(pt, dtype=float)
    lines = edge_lines(poly)
    if signed_distance(lines, pt) >= 0:
        return pt
    best: NDArray | None = None
    bd = np.inf
    p = np.asarray(poly, dtype=float)
    for a, b in zip(p, np.roll(p, -1, axis=0), strict=True):
        d = b - a
        s = np.clip(np.dot(pt - a, d) / max(np.dot(d, d), 1e-12), 0, 1)
        q = a + s * d
        dist = float(np.linalg.norm(pt - q))
        if dist < bd:
            best, bd = q, dist
    assert best is not None  # a polygon has at least one edge
    return best


def fit_plane(points: NDArray) -> tuple[NDArray, float]:
    """Least-squares plane z = a x + b y + c through (n, 3) points; returns ((a, b), c)."""
    P = np.asarray(points, dtype=float)
    A = np.c_[P[:, 0], P[:, 1], np.ones(len(P))]
    sol, *_ = np.linalg.lstsq(A, P[:, 2], rcond=None)
    return sol[:2], float(sol[2])


def shrink_or_self(poly_or_points: NDArray, margin: float) -> NDArray:
    """shrink(ccw(points), margin), falling back to smaller margins, then the polygon itself."""
    poly = ccw(poly_or_points)
    for mg in (margin, margin / 2, margin / 4):
        out = shrink(poly, mg)
        if len(out) >= 3:
            return out
    return poly


def _safe(a: NDArray, b: NDArray, margin: float) -> list:
    pa, pb = _ccw(_points(a)), _ccw(_points(b))
    inter = _clip(pa, pb)
    if len(inter) < 3:
        inter = pa
    for m in (margin, margin / 2, margin / 4, 0.0):
        poly = _shrink(inter, m)
        if len(poly) >= 3:
            return poly
    return inter


def safe_polygon(a: NDArray, b: NDArray, margin: float) -> NDArray:
    """Intersection (k, 2) of two support polygons (vertices (m, 2), any order), shrunk by up to
    margin [m] (by less when the full margin would leave nothing): where the CoP may end a phase
    so that it is also inside the next phase's support."""
    return _array(_safe(a, b, float(margin)))


def safe_centroid(a: NDArray, b: NDArray, margin: float) -> NDArray:
    """centroid(safe_polygon(a, b, margin)) (2,) [m], without the array in between."""
    return _centroid(_safe(a, b, float(margin)))
