"""HeightMap lookups against closed forms: a tilted plane, clamping, holes."""

import numpy as np
import pytest

from locoplan.errors import TerrainError
from locoplan.terrain import HeightMap


def plane_map(a=0.3, b=0.2, c=-0.1, shape=(41, 61), res=0.05, origin=(-1.0, 0.5)):
    ys = origin[1] + np.arange(shape[0]) * res
    xs = origin[0] + np.arange(shape[1]) * res
    z = a + b * xs[None, :] + c * ys[:, None]
    return HeightMap(z=z, resolution=res, origin=origin, name="plane")


def test_grid_convention_row0_is_smallest_y():
    z = np.zeros((3, 4))
    z[0, 3] = 1.0  # smallest y, largest x
    hm = HeightMap(z=z, resolution=0.5, origin=(10.0, 20.0))
    assert hm.height(11.5, 20.0) == pytest.approx(1.0)
    assert hm.height(10.0, 21.0) == pytest.approx(0.0)
    assert (hm.x_max, hm.y_max) == (11.5, 21.0)
    assert hm.shape == (3, 4)


def test_bilinear_is_exact_on_a_plane_for_any_shape():
    hm = plane_map()
    rng = np.random.default_rng(1)
    x = rng.uniform(hm.x_min, hm.x_max, size=(50, 4))
    y = rng.uniform(hm.y_min, hm.y_max, size=(50, 4))
    assert hm.height(x, y).shape == (50, 4)
    np.testing.assert_allclose(hm.height(x, y), 0.3 + 0.2 * x - 0.1 * y, atol=1e-12)


def test_normal_of_a_plane():
    hm = plane_map()
    x = np.array([[-0.5, 0.0], [1.0, 1.5]])
    n = hm.normal(x, np.full_like(x, 1.2))
    assert n.shape == (2, 2, 3)
    expected = np.array([-0.2, 0.1, 1.0]) / np.linalg.norm([-0.2, 0.1, 1.0])
    np.testing.assert_allclose(n, np.broadcast_to(expected, n.shape), atol=1e-12)


def test_points_off_the_map_take_the_nearest_border_value():
    hm = plane_map()
    far = hm.height(np.array([-50.0, 50.0]), np.array([0.9, 0.9]))
    edge = hm.height(np.array([hm.x_min, hm.x_max]), np.array([0.9, 0.9]))
    np.testing.assert_allclose(far, edge)


def test_is_hole_below_threshold_only():
    z = np.zeros((21, 21))
    z[:, 10:] = -0.5
    hm = HeightMap(z=z, resolution=0.1, hole_below=-0.2)
    assert hm.is_hole(np.array([0.2, 1.5]), np.array([1.0, 1.0])).tolist() == [False, True]
    no_holes = HeightMap(z=z, resolution=0.1)
    assert not no_holes.is_hole(np.array([1.5]), np.array([1.0])).any()


def test_z_is_read_only_copy():
    z = np.zeros((5, 5))
    hm = HeightMap(z=z, resolution=0.1)
    z[0, 0] = 1.0
    assert hm.z[0, 0] == 0.0
    with pytest.raises(ValueError):
        hm.z[0, 0] = 2.0


@pytest.mark.parametrize("z,res", [(np.full((3, 3), np.nan), 0.1), (np.zeros((3, 3)), 0.0),
                                   (np.zeros(5), 0.1)])
def test_invalid_grids_are_rejected(z, res):
    with pytest.raises(TerrainError):
        HeightMap(z=z, resolution=res)


def test_compiled_bilinear_is_numpys_bit_for_bit():
    """The compiled lookup (heightmap.bilinear) against the numpy formula it replaced
    (bilinear_numpy), on float64 and float32 grids (the cost map's), strided and read-only
    ones, points on and off the map, on nodes and cell edges, any shape; NaN points give NaN
    where numpy's index would fail."""
    from locoplan.terrain.heightmap import bilinear, bilinear_numpy

    rng = np.random.default_rng(7)
    base = rng.normal(0.0, 0.3, size=(37, 53))
    grids = [base, base.astype(np.float32), base[::2, ::3], np.asfortranarray(base)]
    grids[0].setflags(write=False)
    origin, res = (-0.4, 1.1), 0.02
    nodes = origin[0] + res * np.arange(0, 53, 5)
    for g in grids:
        ny, nx = g.shape
        for shape in [(), (7,), (3, 40), (2, 5, 9)]:
            x = rng.uniform(origin[0] - 0.2, origin[0] + nx * res + 0.2, shape)
            y = rng.uniform(origin[1] - 0.2, origin[1] + ny * res + 0.2, shape)
            a, b = bilinear(g, origin, res, x, y), bilinear_numpy(g, origin, res, x, y)
            assert type(a) is type(b) and np.shape(a) == np.shape(b) == shape
            np.testing.assert_array_equal(a, b)
        # exactly on nodes and edges, and broadcast (a row of x against a column of y)
        yy = origin[1] + res * np.arange(ny)[:, None]
        np.testing.assert_array_equal(bilinear(g, origin, res, nodes[None, :], yy),
                                      bilinear_numpy(g, origin, res, nodes[None, :], yy))
    out = bilinear(base, origin, res, np.array([np.nan, 0.0, 0.1]), np.array([1.2, np.nan, 1.3]))
    assert np.isnan(out[:2]).all() and out[2] == bilinear_numpy(base, origin, res, 0.1, 1.3)
