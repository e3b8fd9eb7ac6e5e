"""Support polygons: ordering, edge lines, shrinking by a margin, intersection, plane fit.

Polygons are (n, 2) arrays of counter-clockwise vertices [m]. Edge lines are (n, 3) arrays
l = (a, b, c) with (a, b) the unit inward normal, so that l . [p; 1] >= 0 inside (paper.md
section 4: l(F)^T [p; 1] > 0).
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray


def ccw(points: NDArray) -> NDArray:
    """Order 2-D points counter-clockwise around their centroid (convex position assumed)."""
    pts = np.asarray(points, dtype=float)[:, :2]
    c = pts.mean(axis=0)
    ang = np.arctan2(pts[:, 1] - c[1], pts[:, 0] - c[0])
    return pts[np.argsort(ang)]


def edge_lines(poly: NDArray) -> NDArray:
    """(n, 3) normalized edge lines of a ccw polygon; positive inside."""
    # on Python floats, numpy's arithmetic in its order (the norm of (-dy, dx) is
    # sqrt(dy * dy + dx * dx), then +1e-12): the same bits without per-call overhead
    pts = np.asarray(poly, dtype=float).tolist()
    out = []
    for k, (px, py) in enumerate(pts):
        qx, qy = pts[(k + 1) % len(pts)]
        dx, dy = qx - px, qy - py
        norm = math.sqrt(dy * dy + dx * dx) + 1e-12
        nx, ny = -dy / norm, dx / norm
        out.append((nx, ny, -(nx * px + ny * py)))
    return np.array(out, dtype=float).reshape(-1, 3)


def signed_distance(lines: NDArray, pts: NDArray) -> NDArray:
    """Smallest edge distance [m] of points (..., 2) to a polygon given by its lines (n, 3).

    Positive inside, negative outside (by the most violated edge).
    """
    pts = np.asarray(pts, dtype=float)
    d = pts[..., None, 0] * lines[:, 0] + pts[..., None, 1] * lines[:, 1] + lines[:, 2]
    return d.min(axis=-1)


def clip(subject: NDArray, clipper: NDArray) -> NDArray:
    """Intersection of two convex ccw polygons (Sutherland-Hodgman); (k, 2), maybe empty."""
    out = np.asarray(subject, dtype=float)
    for line in edge_lines(clipper):
        out = _clip_halfplane(out, line)
    return out


def shrink(poly: NDArray, margin: float) -> NDArray:
    """The convex polygon with every edge moved inward by margin [m] (empty if it vanishes)."""
    out = np.asarray(poly, dtype=float)
    for line in edge_lines(poly) - np.array([0.0, 0.0, margin]):
        out = _clip_halfplane(out, line)
    return out


def _clip_halfplane(poly: NDArray, line: NDArray) -> NDArray:
    # on Python floats: the same IEEE arithmetic, in the same order, as on numpy scalars (the
    # same bits), without numpy's per-scalar overhead (this loop was ~10 % of a replan)
    if len(poly) == 0:
        return poly
    a, b, c = (float(v) for v in line)
    pts = poly.tolist()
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
    return _dedupe(np.array(res, dtype=float).reshape(-1, 2))


def _dedupe(poly: NDArray, tol: float = 1e-9) -> NDArray:
    """Drop vertices that repeat their predecessor (cyclically)."""
    if len(poly) < 2:
        return poly
    pts = poly.tolist()
    keep = [math.sqrt((x - pts[k - 1][0]) ** 2 + (y - pts[k - 1][1]) ** 2) > tol
            for k, (x, y) in enumerate(pts)]
    return poly[keep]


def centroid(poly: NDArray) -> NDArray:
    """Area centroid [m] of a polygon (vertex mean if degenerate)."""
    p = np.asarray(poly, dtype=float)
    if len(p) < 3:
        return p.mean(axis=0)
    x, y = p[:, 0], p[:, 1]
    xn, yn = np.roll(x, -1), np.roll(y, -1)
    cr = x * yn - xn * y
    area = cr.sum() / 2
    if abs(area) < 1e-12:
        return p.mean(axis=0)
    return np.array([((x + xn) * cr).sum(), ((y + yn) * cr).sum()]) / (6 * area)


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


def safe_polygon(a: NDArray, b: NDArray, margin: float) -> NDArray:
    """Intersection (k, 2) of two support polygons (vertices (m, 2), any order), shrunk by up to
    margin [m] (by less when the full margin would leave nothing): where the CoP may end a phase
    so that it is also inside the next phase's support."""
    pa, pb = ccw(a), ccw(b)
    inter = clip(pa, pb)
    if len(inter) < 3:
        inter = pa
    for m in (margin, margin / 2, margin / 4, 0.0):
        poly = shrink(inter, m)
        if len(poly) >= 3:
            return poly
    return inter
