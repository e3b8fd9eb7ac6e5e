"""Cost terms and the vectorized geometry of the horizon model, against hand-computed cases and
the scalar helpers they vectorize (support.py, cart_table.py)."""

from __future__ import annotations

import numpy as np
import pytest

from locoplan.planning import cart_table, costs, support
from locoplan.planning.horizon import batch_distance, batch_plane, phase_end

SQUARE = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]])  # ccw unit square


def test_step_terms_are_squares_of_summed_deviations():
    t_end = np.array([[0.5, 1.0, 1.5], [0.4, 0.8, 1.2]])
    t_nom = np.array([0.5, 1.0, 1.5])
    np.testing.assert_allclose(costs.step_duration(t_end, t_nom), [0.0, (0.1 + 0.2 + 0.3) ** 2])
    d = np.array([[0.1, 0.2, 0.3]])
    assert costs.step_length(d, np.array([0.0, 0.0, 0.0]))[0] == pytest.approx(0.36)


def test_velocity_tracking_by_hand():
    disp = np.array([[0.3, 0.0], [0.6, 0.12]])
    out = costs.velocity(disp, np.array([2.0, 2.0]), np.array([0.15, 0.0]))
    np.testing.assert_allclose(out, [0.0, 0.15**2 + 0.06**2])


def test_terrain_penalty_above_threshold_and_holes():
    cost = np.array([[0.0, 0.5, 0.9, 0.2]])
    hole = np.array([[False, False, False, True]])
    # 0 + 0.5 + (0.9 + 2 * 0.5^2) + (1 + 2 * 1^2)
    assert costs.terrain(cost, hole, 0.8, 2.0)[0] == pytest.approx(0.5 + 1.4 + 3.0)


def test_stability_counts_margin_violations_only():
    margins = np.array([[[0.3, 0.2, 0.12]], [[0.05, -0.1, 0.2]]])  # (P=2, H=1, K=3)
    np.testing.assert_allclose(costs.stability(margins, 0.1), [0.0, 0.05 + 0.2])


def test_pendulum_band():
    L = np.array([[[0.55, 0.56]], [[0.40, 0.70]]])
    np.testing.assert_allclose(costs.pendulum(L, 0.45, 0.65), [0.0, 0.05 + 0.05])


def test_batch_distance_matches_support_signed_distance():
    rng = np.random.default_rng(0)
    pts = rng.uniform(-0.5, 1.5, (5, 7, 2))
    poly = np.broadcast_to(SQUARE, (5, 4, 2))
    d = batch_distance(poly, np.roll(poly, -1, axis=1), pts)
    ref = support.signed_distance(support.edge_lines(SQUARE), pts)
    np.testing.assert_allclose(d, ref, atol=1e-12)
    assert batch_distance(SQUARE[None], np.roll(SQUARE, -1, 0)[None],
                          np.array([[[0.5, 0.5]]]))[0, 0] == pytest.approx(0.5)


def test_batch_plane_matches_least_squares_fit():
    rng = np.random.default_rng(1)
    pts = rng.uniform(-0.4, 0.4, (6, 4, 3))
    a, b = batch_plane(pts)
    for i in range(6):
        (ra, rb), _ = support.fit_plane(pts[i])
        assert a[i] == pytest.approx(ra, abs=1e-9)
        assert b[i] == pytest.approx(rb, abs=1e-9)


def test_phase_end_matches_cart_table():
    rng = np.random.default_rng(2)
    x0, v0, p0, dp = (rng.uniform(-0.3, 0.3, (9, 2)) for _ in range(4))
    T, w = rng.uniform(0.2, 0.9, 9), cart_table.omega(rng.uniform(0.45, 0.65, 9))
    x, v = phase_end(x0, v0, p0, dp, T, w)
    xr, vr = cart_table.end_state(x0, v0, p0, dp, T, w)
    np.testing.assert_allclose(x, xr, atol=1e-12)
    np.testing.assert_allclose(v, vr, atol=1e-12)


class _Grid:
    """A tiny cost map: 1 outside a 0.2 m square stone centred at (1, 0), 0 on it."""

    def cost(self, x, y):
        return np.where((np.abs(np.asarray(x) - 1.0) < 0.1) & (np.abs(np.asarray(y)) < 0.1),
                        0.0, 1.0)


class _Flat:
    def is_hole(self, x, y):
        return np.zeros(np.broadcast(x, y).shape, dtype=bool)

    def contains(self, x, y):
        return np.ones(np.broadcast(x, y).shape, dtype=bool)


def test_best_offsets_finds_the_stone_and_prefers_the_nominal():
    nominal = np.array([[0.88, 0.05], [1.0, 0.0]])
    off = costs.best_offsets(_Grid(), _Flat(), nominal, (0.34, 0.28), 0.02)
    end = nominal + off
    assert np.all(np.abs(end[:, 0] - 1.0) < 0.1) and np.all(np.abs(end[:, 1]) < 0.1)
    np.testing.assert_allclose(off[1], [0.0, 0.0], atol=1e-9)  # already on the stone


def test_polygon_helpers_on_floats_are_numpys_arithmetic_bit_for_bit():
    """support.edge_lines and the clipping's duplicate-vertex test run on Python floats for
    speed; numpy's vectorized formulas (written out here) are their reference, bit for bit, on
    random polygons with repeated vertices among them; and a clip of two known squares."""
    rng = np.random.default_rng(3)
    for _ in range(2000):
        P = rng.normal(0.0, 0.4, (int(rng.integers(3, 9)), 2))
        if rng.random() < 0.3:
            P[1] = P[0]
        q = np.roll(P, -1, axis=0) - P
        n = np.stack([-q[:, 1], q[:, 0]], axis=1)
        n /= np.linalg.norm(n, axis=1, keepdims=True) + 1e-12
        ref = np.concatenate([n, -(n * P).sum(axis=1)[:, None]], axis=1)
        np.testing.assert_array_equal(support.edge_lines(P), ref)
        keep = np.linalg.norm(P - np.roll(P, 1, axis=0), axis=1) > 1e-9
        np.testing.assert_array_equal(support._array(support._dedupe_list(P.tolist())), P[keep])
    a = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]])
    inter = support.clip(a, a + 0.5)
    assert support.centroid(inter) == pytest.approx([0.75, 0.75])
    assert len(inter) == 4


def _ccw_numpy(points):
    pts = np.asarray(points, dtype=float)[:, :2]
    c = pts.mean(axis=0)
    return pts[np.argsort(np.arctan2(pts[:, 1] - c[1], pts[:, 0] - c[0]))]


def _centroid_numpy(p):
    if len(p) < 3:
        return p.mean(axis=0)
    x, y = p[:, 0], p[:, 1]
    xn, yn = np.roll(x, -1), np.roll(y, -1)
    cr = x * yn - xn * y
    area = cr.sum() / 2
    if abs(area) < 1e-12:
        return p.mean(axis=0)
    return np.array([((x + xn) * cr).sum(), ((y + yn) * cr).sum()]) / (6 * area)


def _halfplane_numpy(poly, line):
    """Sutherland-Hodgman against one line on numpy scalars, then the duplicate test."""
    if len(poly) == 0:
        return poly
    a, b, c = line
    res, s = [], poly[-1]
    ds = a * s[0] + b * s[1] + c
    for e in poly:
        de = a * e[0] + b * e[1] + c
        if de >= 0:
            if ds < 0:
                res.append(s + (e - s) * ds / (ds - de))
            res.append(e)
        elif ds >= 0:
            res.append(s + (e - s) * ds / (ds - de))
        s, ds = e, de
    out = np.array(res, dtype=float).reshape(-1, 2)
    if len(out) < 2:
        return out
    return out[np.linalg.norm(out - np.roll(out, 1, axis=0), axis=1) > 1e-9]


def _safe_numpy(a, b, margin):
    pa, pb = _ccw_numpy(a), _ccw_numpy(b)
    inter = pa
    for line in support.edge_lines(pb):
        inter = _halfplane_numpy(inter, line)
    if len(inter) < 3:
        inter = pa
    for m in (margin, margin / 2, margin / 4, 0.0):
        poly = inter
        for line in support.edge_lines(inter) - np.array([0.0, 0.0, m]):
            poly = _halfplane_numpy(poly, line)
        if len(poly) >= 3:
            return poly
    return inter


def test_safe_polygons_on_floats_are_numpys_bit_for_bit():
    """support's ccw, clipping, shrinking, centroid and their safe_polygon / safe_centroid run
    on Python floats (numpy's pairwise sum emulated for the centroid's 8-vertex polygons); the
    numpy formulas they replaced (written out above) are their reference, bit for bit, on the
    support pairs of random stances: 3 and 4 feet, overlapping, disjoint, nearly degenerate."""
    rng = np.random.default_rng(12)
    sizes = set()
    for _ in range(3000):
        feet = rng.normal(0.0, 0.25, (4, 3)) + [[0.37, 0.2, 0], [-0.37, 0.2, 0],
                                               [-0.37, -0.2, 0], [0.37, -0.2, 0]]
        a = feet[rng.permutation(4)[:int(rng.integers(3, 5))]]
        b = feet[rng.permutation(4)[:int(rng.integers(3, 5))]] + rng.normal(0, 0.1, 3)
        if rng.random() < 0.1:
            b = b + [3.0, 0.0, 0.0]  # disjoint: the intersection falls back to a
        margin = float(rng.uniform(0.0, 0.15))
        np.testing.assert_array_equal(support.ccw(a), _ccw_numpy(a))
        ref = _safe_numpy(a, b, margin)
        got = support.safe_polygon(a, b, margin)
        np.testing.assert_array_equal(got, ref)
        np.testing.assert_array_equal(support.centroid(got), _centroid_numpy(ref))
        np.testing.assert_array_equal(support.safe_centroid(a, b, margin), _centroid_numpy(ref))
        sizes.add(len(ref))
        inter = support.clip(_ccw_numpy(a), _ccw_numpy(b))
        if len(inter) >= 3:
            np.testing.assert_array_equal(support.centroid(inter), _centroid_numpy(inter))
    # octagons (numpy sums 8 numbers pairwise) and degenerate ones (the vertex mean)
    for _ in range(500):
        t = np.sort(rng.uniform(0, 2 * np.pi, 8))
        octagon = np.stack([np.cos(t), np.sin(t)], axis=1) * rng.uniform(0.1, 1.0)
        np.testing.assert_array_equal(support.centroid(octagon), _centroid_numpy(octagon))
    line = np.array([[0.0, 0.0], [1.0, 1.0], [2.0, 2.0]])
    np.testing.assert_array_equal(support.centroid(line), _centroid_numpy(line))
    assert {3, 4} <= sizes
