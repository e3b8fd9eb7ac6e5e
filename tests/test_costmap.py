"""Cost map against terrains with known answers: flat, a step at a known x, ramps, holes, domes."""

import math

import cv2
import numpy as np
import pytest
from omegaconf import OmegaConf

from locoplan.errors import ConfigError
from locoplan.paths import configs_dir
from locoplan.terrain import CostMap, HeightMap, log_barrier, write_terrain_picture

RES = 0.02
CFG = OmegaConf.load(configs_dir() / "config.yaml").costmap  # window 0.12 m


def grid(nx=151, ny=101):
    ys, xs = np.mgrid[0:ny, 0:nx] * RES
    return xs, ys


def hmap(z, hole_below=None):
    return HeightMap(z=z, resolution=RES, hole_below=hole_below, name="test")


def test_log_barrier_closed_form():
    f = np.array([0.0, 0.01, 0.035, 0.04, 0.06, 1.0], np.float32)
    t = log_barrier(f.copy(), 0.01, 0.06)
    expected = [0.0, 0.0, math.log(2.0), -math.log(1 - 0.6), 1.0, 1.0]
    np.testing.assert_allclose(t, np.minimum(expected, 1.0), atol=1e-6)


def test_flat_ground_costs_zero_even_far_from_zero_height():
    xs, _ = grid()
    cm = CostMap(hmap(np.full(xs.shape, 7.3)), CFG)
    assert np.all(cm.total == 0.0)
    assert np.all(cm.cost(xs, xs * 0 + 1.0) == 0.0)


def test_step_edge_costs_within_the_window_and_nothing_beyond():
    xs, _ys = grid()
    z = np.where(xs >= 1.5 - 1e-9, 0.10, 0.0)  # low for x <= 1.48, high from 1.50
    cm = CostMap(hmap(z), CFG)
    edge = 1.49  # halfway between the last low and first high node
    d = np.abs(xs[0] - edge)
    row = cm.total[50]
    half = 0.12 / 2
    assert np.all(row[d < half] > 0.0), "every cell whose window reaches the edge costs"
    assert row[d < 0.02].min() > 0.6, "next to the edge it is high"
    assert np.all(row[d > half] == 0.0), "beyond the window it is free"


@pytest.mark.parametrize("deg", [5.0, 10.0, 30.0])
def test_ramp_slope_feature_is_its_angle(deg):
    xs, _ = grid()
    z = np.tan(np.deg2rad(deg)) * xs
    cm = CostMap(hmap(z), CFG)
    inner = cm.features["slope"][5:-5, 5:-5]
    np.testing.assert_allclose(inner, np.deg2rad(deg), atol=2e-5)
    np.testing.assert_allclose(cm.feature("slope", 1.0, 1.0), np.deg2rad(deg), atol=2e-5)


def test_slope_is_direction_independent():
    xs, ys = grid()
    a, heading = np.deg2rad(20.0), 0.7
    z = np.tan(a) * (np.cos(heading) * xs + np.sin(heading) * ys)
    cm = CostMap(hmap(z), CFG)
    np.testing.assert_allclose(cm.features["slope"][5:-5, 5:-5], a, atol=2e-5)


def test_holes_cost_the_maximum():
    xs, ys = grid()
    z = np.zeros(xs.shape)
    hole = (np.abs(xs - 1.5) < 0.3) & (np.abs(ys - 1.0) < 0.3)
    z[hole] = -0.3
    cm = CostMap(hmap(z, hole_below=-0.1), CFG)
    assert np.array_equal(cm.holes, hole)
    assert np.all(cm.total[hole] == 1.0)
    assert cm.cost(1.5, 1.0) == 1.0 and cm.cost(0.3, 0.3) == 0.0


def test_curvature_domes_cost_bowls_do_not():
    xs, ys = grid()
    c = 0.4  # z = -c r^2: laplacian -4c, i.e. convexity 4c = 1.6 1/m
    r2 = (xs - 1.5) ** 2 + (ys - 1.0) ** 2
    dome, bowl = CostMap(hmap(-c * r2), CFG), CostMap(hmap(c * r2), CFG)
    np.testing.assert_allclose(dome.features["curvature"][20:-20, 20:-20], 4 * c, rtol=1e-3)
    assert np.all(bowl.features["curvature"][4:-4, 4:-4] == 0.0)  # borders are replicated


def test_lookup_is_vectorized_over_a_population():
    xs, _ = grid()
    z = np.where(xs >= 1.5, 0.1, 0.0)
    cm = CostMap(hmap(z), CFG)
    rng = np.random.default_rng(0)
    x, y = rng.uniform(0, 3, (450, 4)), rng.uniform(0, 2, (450, 4))
    c = cm.cost(x, y)
    assert c.shape == (450, 4) and np.all((c >= 0) & (c <= 1))
    ix, iy = 74, 50  # at a node the lookup is the cell value
    assert cm.cost(ix * RES, iy * RES) == pytest.approx(cm.total[iy, ix])


def test_weights_pick_features():
    xs, _ = grid()
    z = np.tan(np.deg2rad(40.0)) * xs  # slope only (a plane has no convexity)
    only_curv = OmegaConf.merge(CFG, {"weights": {"height_deviation": 0, "slope": 0}})
    assert np.all(CostMap(hmap(z), only_curv).total[5:-5, 5:-5] == 0.0)
    only_slope = OmegaConf.merge(CFG, {"weights": {"height_deviation": 0, "curvature": 0}})
    t = log_barrier(np.array([np.deg2rad(40.0)], np.float32), 0.1, 1.22)[0]
    np.testing.assert_allclose(CostMap(hmap(z), only_slope).total[5:-5, 5:-5], t, atol=1e-4)


@pytest.mark.parametrize("bad,what", [({"slope": {"flat": 1.0, "max": 0.5}}, "costmap.slope"),
                                      ({"window": "wide"}, "costmap.window"),
                                      ({"weights": {"slope": -1.0}}, "costmap.weights.slope")])
def test_bad_costmap_config(bad, what):
    with pytest.raises(ConfigError) as info:
        CostMap(hmap(np.zeros((50, 70))), OmegaConf.merge(CFG, bad))
    assert info.value.what == what


def brute_edge_distance(z, step):
    """Distance [m] of every node to the nearest node with an 8-neighbour lower by > step."""
    ny, nx = z.shape
    pad = np.pad(z, 1, mode="edge")
    low = np.min([pad[1 + dy:1 + dy + ny, 1 + dx:1 + dx + nx]
                  for dy in (-1, 0, 1) for dx in (-1, 0, 1)], axis=0)
    ey, ex = np.nonzero(z - low > step)
    iy, ix = np.mgrid[0:ny, 0:nx]
    d = np.hypot(iy[..., None] - ey, ix[..., None] - ex).min(axis=-1)
    return d * RES


def test_edge_distance_matches_brute_force_on_rubble():
    rng = np.random.default_rng(3)
    blocks = rng.uniform(0.0, 0.12, (6, 8))
    z = np.kron(blocks, np.ones((5, 5)))  # 10 cm blocks of random height
    cm = CostMap(hmap(z), CFG, foot_radius=0.02175)
    np.testing.assert_allclose(cm.edge_distance, brute_edge_distance(z, 0.05), atol=1e-3)


def test_footprint_keeps_the_foot_sphere_off_a_rim():
    xs, _ = grid()
    z = np.where(xs <= 1.0 + 1e-9, 0.0, -0.5)  # a top ending at node x = 1.00, then a drop
    r, tol = 0.02175, float(CFG.footprint.tolerance)
    cm = CostMap(hmap(z), CFG, foot_radius=r)
    row = cm.unsupported[50]
    top = xs[0] <= 1.0 + 1e-9
    near = top & (1.0 - xs[0] < r + tol - 1e-9)
    assert np.array_equal(row & top, near), "top nodes within radius + tolerance of the rim"
    d = 1.0 - xs[0][near]  # distance of each near node from the rim node
    np.testing.assert_allclose(cm.total[50][near], 1.0 - 0.2 * d / (r + tol), atol=1e-6)
    assert cm.cost(1.0, 1.0) == 1.0, "the rim itself costs the maximum"
    # the window features alone grade the rim's neighbourhood below the planner's threshold
    assert CostMap(hmap(z), CFG).cost(0.98, 1.0) < 0.8 < cm.cost(0.98, 1.0)
    # a drop the leg absorbs (below edge_step) is no rim
    shallow = CostMap(hmap(np.where(xs <= 1.0, 0.0, -0.03)), CFG, foot_radius=r)
    assert not shallow.unsupported.any()


@pytest.mark.slow
def test_picture_is_written(tmp_path):
    xs, _ = grid()
    z = np.where(xs >= 1.5, -0.3, 0.0)
    hm = HeightMap(z=z, resolution=RES, start=(0.6, 1.0), goal_x=2.5, hole_below=-0.1)
    out = write_terrain_picture(CostMap(hm, CFG), tmp_path / "run" / "terrain.png")
    img = cv2.imread(str(out))
    assert img is not None and img.shape[1] > img.shape[0] > 100


def test_window_cells_are_the_nodes_within_half_the_window():
    from locoplan.terrain.costmap import window_cells

    assert [window_cells(0.12, r) for r in (0.01, 0.02, 0.03, 0.04, 0.05)] == [13, 7, 5, 3, 3]
    assert window_cells(0.12, 0.2) == 3  # never less than 3


@pytest.mark.parametrize("x0", [0.88, 0.90])  # stone edges on the 4 cm nodes, or between
def test_a_20cm_stone_has_the_same_safe_area_at_2_and_4_cm(x0):
    """The window is metres, not cells: a 20 cm stone keeps the same zero-cost square (its top
    shrunk by half the 0.12 m window: 8 cm) within one 4 cm cell at 0.02 and 0.04 m/cell."""
    fx, fy = np.meshgrid(np.arange(0.7, 1.3, 0.002), np.arange(0.3, 0.9, 0.002))
    spans = {}
    for res in (0.02, 0.04):
        xs, ys = np.meshgrid(np.arange(0, 2.0 + 1e-9, res), np.arange(0, 1.2 + 1e-9, res))
        top = ((xs >= x0 - 1e-9) & (xs <= x0 + 0.2 + 1e-9)
               & (ys >= 0.48 - 1e-9) & (ys <= 0.68 + 1e-9))
        hm = HeightMap(z=np.where(top, 0.1, 0.0), resolution=res, hole_below=0.05)
        safe = CostMap(hm, CFG, foot_radius=0.02175).cost(fx, fy) < 1e-6
        assert safe.any(), f"a 20 cm stone at {res} m/cell has no safe point"
        spans[res] = (np.ptp(fx[safe]), np.ptp(fy[safe]))
    assert spans[0.02] == pytest.approx((0.08, 0.08), abs=0.003)  # the top less the window
    assert spans[0.04] == pytest.approx(spans[0.02], abs=0.04 + 0.003)
