"""The force QP: feasible wrenches are produced exactly; infeasible ones stay inside the cones."""

import numpy as np
import pytest

from locoplan.control.force_qp import (
    ForceQP,
    ForceQPBuilder,
    QPSolveError,
    build_force_qp,
    cone_rows,
    tangent_basis,
    wrench_matrix,
)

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


def _tick_sequence(n_ticks=60, seed=7):
    """A seeded sequence of controller-like ticks: the stance set changes (4, 3 and 2 feet,
    different legs), the feet, CoM and normals move a little, and each tick's wrench is the net
    wrench of forces drawn inside the cones (feasible by construction)."""
    rng = np.random.default_rng(seed)
    sets = [(0, 1, 2, 3), (0, 1, 2), (1, 2, 3), (0, 3), (0, 1, 2, 3), (0, 2, 3), (1, 2)]
    ticks = []
    for k in range(n_ticks):
        legs = list(sets[(k // 7) % len(sets)])  # 7 ticks per contact set
        feet = FEET[legs] + rng.normal(0.0, 0.01, (len(legs), 3))
        com = COM + rng.normal(0.0, 0.01, 3)
        tilt = (k // 7) % 2 * 0.15  # every other set on a slope
        normals = np.tile([tilt, 0.0, 1.0], (len(legs), 1))
        nrm = normals / np.linalg.norm(normals, axis=1, keepdims=True)
        t = np.cross(nrm, [0.0, 1.0, 0.0])
        t /= np.linalg.norm(t, axis=1, keepdims=True)
        fn = rng.uniform(60.0, 300.0, len(legs))
        ft = rng.uniform(-0.3, 0.3, len(legs)) * MU * fn  # well inside the pyramid
        f = fn[:, None] * nrm + ft[:, None] * t
        fz_max = rng.uniform(400.0, 800.0, len(legs))
        ticks.append((legs, feet, com, normals, _net_wrench_about(f, feet, com), fz_max))
    return ticks


def _net_wrench_about(f, feet, com):
    force = f.sum(axis=0)
    moment = sum(np.cross(p - com, fi) for p, fi in zip(feet, f, strict=True))
    return np.concatenate([force, moment])


def test_persistent_solver_is_a_fresh_solve_over_changing_contacts():
    """One ForceQP kept over the ticks (its solvers updated in place) and ForceQPBuilder's
    problems give bitwise the forces of a new solver set up on build_force_qp's problem; and
    the forces produce the demanded (feasible) wrench, checked without wrench_matrix."""
    weight = np.array([1.0, 1.0, 1.0, 10.0, 10.0, 10.0])
    reg = 1e-6
    kept, builder = ForceQP(), ForceQPBuilder(MU, weight, reg)
    sizes = set()
    for legs, feet, com, normals, b, fz_max in _tick_sequence():
        fz_min = np.minimum(10.0, 0.5 * fz_max)
        G = np.asfortranarray(cone_rows(normals, MU))
        fresh_prob = build_force_qp(wrench_matrix(feet, com), b, normals, MU, fz_min, fz_max,
                                    weight, reg)
        prob = builder.build(feet, com, b, G, fz_min, fz_max)
        for name in ("P", "c", "G", "h_l", "h_u"):
            assert np.array_equal(getattr(prob, name), getattr(fresh_prob, name)), name
        f = kept.solve(prob)
        assert np.array_equal(f, ForceQP().solve(fresh_prob))
        f = f.reshape(-1, 3)
        np.testing.assert_allclose(_net_wrench_about(f, feet, com), b, atol=0.05)
        sizes.add(len(legs))
    assert sizes == {2, 3, 4} and set(kept._solvers) == {6, 9, 12}


def test_a_failed_solve_is_a_fresh_solvers_failure_too():
    """With too few iterations (7: about half of these ticks converge), the kept solver fails
    exactly where a fresh one does, and after a failure it solves as a fresh one."""
    weight, reg = np.ones(6), 1e-6
    kept, builder = ForceQP(max_iter=7), ForceQPBuilder(MU, weight, reg)
    outcomes = []
    for _legs, feet, com, normals, b, fz_max in _tick_sequence(30, seed=3):
        fz_min = np.minimum(10.0, 0.5 * fz_max)
        G = np.asfortranarray(cone_rows(normals, MU))
        prob = builder.build(feet, com, b, G, fz_min, fz_max)
        fresh_prob = build_force_qp(wrench_matrix(feet, com), b, normals, MU, fz_min, fz_max,
                                    weight, reg)
        results = []
        for solver, p in ((kept, prob), (ForceQP(max_iter=7), fresh_prob)):
            try:
                results.append(solver.solve(p))
            except QPSolveError as exc:
                results.append(str(exc))
        if isinstance(results[0], str):
            assert results[0] == results[1]
        else:
            assert np.array_equal(results[0], results[1])
        outcomes.append(isinstance(results[0], str))
    assert any(outcomes) and not all(outcomes)  # both paths exercised
