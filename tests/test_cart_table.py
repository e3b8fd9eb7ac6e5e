"""The cart-table closed form (planning/cart_table.py) against numerical integration.

Reference: x'' = w^2 (x - p(t)), p(t) = p0 + dp t / T, integrated by scipy's solve_ivp (DOP853,
rtol 1e-10), with the energy integral of |x''|^2 as an extra state. Many candidates are
evaluated by the closed form in one vectorized call and compared one by one.
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from locoplan.planning import cart_table

TOL = 1e-6


def candidates(n: int, seed: int = 0):
    """n random phases: x0, v0, p0, dp (n, 2) [m], [m/s]; T (n,) [s]; h (n,) [m]."""
    rng = np.random.default_rng(seed)
    x0 = rng.uniform(-0.2, 0.2, (n, 2))
    v0 = rng.uniform(-0.4, 0.4, (n, 2))
    p0 = x0 + rng.uniform(-0.15, 0.15, (n, 2))
    dp = rng.uniform(-0.3, 0.3, (n, 2))
    T = rng.uniform(0.15, 0.9, n)
    h = rng.uniform(0.45, 0.65, n)
    return x0, v0, p0, dp, T, h


def integrate(x0, v0, p0, dp, T, w, t_eval):
    """Numerical reference for one candidate: x, v, a at t_eval (k,) and the energy at T."""
    def rhs(t, s):
        x, v = s[0:2], s[2:4]
        a = w**2 * (x - (p0 + dp * t / T))
        return np.concatenate([v, a, [a @ a]])

    sol = solve_ivp(rhs, (0.0, T), np.concatenate([x0, v0, [0.0]]), method="DOP853",
                    t_eval=t_eval, rtol=1e-10, atol=1e-12)
    assert sol.success
    x, v, e = sol.y[0:2].T, sol.y[2:4].T, sol.y[4]
    p = p0 + dp * (sol.t[:, None] / T)
    return x, v, w**2 * (x - p), e[-1]


def test_state_matches_numerical_integration_for_many_candidates():
    x0, v0, p0, dp, T, h = candidates(40)
    w = cart_table.omega(h)
    fracs = np.array([0.0, 0.25, 0.5, 0.9, 1.0])
    # one vectorized call for all candidates and sample times: shapes (k, n, 2)
    t = fracs[:, None] * T[None, :]
    x, v, a = cart_table.state(t, x0, v0, p0, dp, T, w)
    assert x.shape == v.shape == a.shape == (len(fracs), len(T), 2)
    for i in range(len(T)):
        xr, vr, ar, _ = integrate(x0[i], v0[i], p0[i], dp[i], T[i], w[i], fracs * T[i])
        np.testing.assert_allclose(x[:, i], xr, atol=TOL, rtol=0)
        np.testing.assert_allclose(v[:, i], vr, atol=TOL, rtol=0)
        np.testing.assert_allclose(a[:, i], ar, atol=TOL, rtol=0)


def test_end_state_and_energy_match_numerical_integration():
    x0, v0, p0, dp, T, h = candidates(40, seed=1)
    w = cart_table.omega(h)
    xe, ve = cart_table.end_state(x0, v0, p0, dp, T, w)
    E = cart_table.energy(x0, v0, p0, dp, T, w)
    assert xe.shape == (40, 2) and E.shape == (40,)
    for i in range(len(T)):
        xr, vr, _, er = integrate(x0[i], v0[i], p0[i], dp[i], T[i], w[i], np.array([T[i]]))
        np.testing.assert_allclose(xe[i], xr[0], atol=TOL, rtol=0)
        np.testing.assert_allclose(ve[i], vr[0], atol=TOL, rtol=0)
        assert E[i] == pytest.approx(er, abs=TOL, rel=1e-8)


def test_initial_conditions_and_cop_law_hold_exactly():
    """x(0) = x0, x'(0) = v0 and x'' = w^2 (x - p) at any t (hand-checkable identities)."""
    x0, v0, p0, dp, T, h = candidates(10, seed=2)
    w = cart_table.omega(h)
    x, v, a = cart_table.state(np.zeros(10), x0, v0, p0, dp, T, w)
    np.testing.assert_allclose(x, x0, atol=1e-12)
    np.testing.assert_allclose(v, v0, atol=1e-12)
    t = 0.3 * T
    x, _, a = cart_table.state(t, x0, v0, p0, dp, T, w)
    np.testing.assert_allclose(a, w[:, None] ** 2 * (x - p0 - dp * 0.3), atol=1e-12)


def test_population_broadcasting_with_shared_phase_parameters():
    """A (P, 2) population with a scalar T and w equals P separate calls."""
    x0, v0, p0, dp, _, _ = candidates(7, seed=3)
    T, w = 0.45, float(cart_table.omega(0.553))
    xe, ve = cart_table.end_state(x0, v0, p0, dp, T, w)
    E = cart_table.energy(x0, v0, p0, dp, T, w)
    for i in range(7):
        xi, vi = cart_table.end_state(x0[i], v0[i], p0[i], dp[i], T, w)
        np.testing.assert_allclose(xe[i], xi, atol=1e-14)
        np.testing.assert_allclose(ve[i], vi, atol=1e-14)
        assert E[i] == pytest.approx(float(cart_table.energy(x0[i], v0[i], p0[i], dp[i], T, w)))


def test_energy_of_a_pendulum_balanced_over_a_still_cop_is_zero():
    """CoM at rest above a fixed CoP: no acceleration at all."""
    z = np.zeros((3, 2))
    x0 = np.array([[0.1, -0.2], [0.0, 0.0], [1.0, 2.0]])
    E = cart_table.energy(x0, z, x0, z, np.array([0.3, 0.5, 0.9]), cart_table.omega(0.55))
    np.testing.assert_allclose(E, 0.0, atol=1e-15)
