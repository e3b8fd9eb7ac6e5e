"""The force QP: feasible wrenches are produced exactly; infeasible ones stay inside the cones."""

import numpy as np
import pytest

from locoplan.control.force_qp import ForceQP, build_force_qp, tangent_basis, wrench_matrix

FEET = np.array([[0.37, 0.32, 0.0], [0.37, -0.32, 0.02], [-0.37, 0.32, -0.01], [-0.37, -0.32, 0.0]])
COM = np.array([0.03, -0.02, 0.55])
MU = 0.7


def _solve(b, feet=FEET, normals=None, reg=1e-6):
    n = len(feet)
    normals = np.tile([0.0, 0.0, 1.0], (n, 1)) if normals is None else normals
    A = wrench_matrix(feet, COM)
    prob = build_force_qp(A, b, normals, MU, np.full(n, 10.0), np.full(n, 800.0),
                          np.ones(6), reg)
    return ForceQP().solve(prob).reshape(n, 3), normals


def _net_wrench(f, feet):
    """Independent of wrench_matrix: sum of forces and of moments r x f about the CoM."""
    force = f.sum(axis=0)
    moment = sum(np.cross(p - COM, fi) for p, fi in zip(feet, f, strict=True))
    return np.concatenate([force, moment])


def _cone_margin(f, normals):
    nrm = normals / np.linalg.norm(normals, axis=1, keepdims=True)
    fn = (f * nrm).sum(axis=1)
    ft = np.linalg.norm(f - fn[:, None] * nrm, axis=1)
    return fn, MU * fn - ft


@pytest.mark.parametrize("b", [
    [0.0, 0.0, 85 * 9.81, 0.0, 0.0, 0.0],
    [40.0, -25.0, 900.0, 15.0, -30.0, 8.0],
    [-60.0, 10.0, 700.0, -20.0, 10.0, -12.0],
])
def test_feasible_wrench_is_produced(b):
    b = np.array(b)
    f, normals = _solve(b)
    np.testing.assert_allclose(_net_wrench(f, FEET), b, atol=0.05 + 1e-4 * np.abs(b).max())
    fn, margin = _cone_margin(f, normals)
    assert (fn >= 10.0 - 1e-4).all() and (fn <= 800.0 + 1e-4).all()
    assert (margin >= -1e-4).all()


def test_three_feet_on_a_slope():
    feet = FEET[:3]
    normals = np.array([[0.2, 0.0, 1.0], [0.0, -0.15, 1.0], [0.1, 0.1, 1.0]])
    b = np.array([20.0, 0.0, 830.0, 5.0, -5.0, 0.0])
    f, _ = _solve(b, feet, normals)
    np.testing.assert_allclose(_net_wrench(f, feet), b, atol=0.5)
    _, margin = _cone_margin(f, normals)
    assert (margin >= -1e-4).all()


def test_infeasible_wrench_stays_inside_the_cones():
    # A lateral force of 1.5 x the weight cannot be produced with mu = 0.7.
    b = np.array([0.0, 1.5 * 833.0, 833.0, 0.0, 0.0, 0.0])
    f, normals = _solve(b)
    fn, margin = _cone_margin(f, normals)
    assert (margin >= -1e-4).all()
    assert (fn <= 800.0 + 1e-4).all()
    assert abs(f.sum(axis=0)[1]) < 1.5 * 833.0  # it could not be met...
    assert f.sum(axis=0)[1] > 0.5 * 833.0        # ...but it pushes as far as the cones allow


def test_tangents_are_orthonormal():
    rng = np.random.default_rng(1)
    n = rng.normal(size=(50, 3))
    n /= np.linalg.norm(n, axis=1, keepdims=True)
    t1, t2 = tangent_basis(n)
    for a, b in ((t1, n), (t2, n), (t1, t2)):
        assert np.abs((a * b).sum(axis=1)).max() < 1e-12
    np.testing.assert_allclose(np.cross(t1, t2), n, atol=1e-12)
