"""Cart-table (linear inverted pendulum) model with a linearly moving CoP, in closed form.

paper.md section 1. Within a phase of duration T [s] the CoP moves linearly,
p(t) = p0 + dp * t / T, and the horizontal CoM obeys x'' = w^2 (x - p), w = sqrt(g / h).

All functions are pure and broadcast over leading dimensions, so a whole CMA-ES population
(shape (P, ...)) is evaluated in one call. The last axis holds the horizontal coordinates
(usually 2: x and y, which are independent).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

GRAVITY = 9.81  # [m/s^2]


def omega(h: ArrayLike, g: float = GRAVITY) -> NDArray:
    """Natural frequency w = sqrt(g / h) [1/s] of a pendulum of length h [m]."""
    return np.sqrt(g / np.asarray(h, dtype=float))


def coefficients(
    x0: ArrayLike, v0: ArrayLike, p0: ArrayLike, dp: ArrayLike, T: ArrayLike, w: ArrayLike
) -> tuple[NDArray, NDArray]:
    """beta1, beta2 [m] of the closed form (paper.md section 1).

    x0 [m], v0 [m/s], p0 [m], dp [m]: (..., d); T [s], w [1/s]: broadcastable to (...,).
    """
    x0, v0, p0, dp = (np.asarray(a, dtype=float) for a in (x0, v0, p0, dp))
    T = np.asarray(T, dtype=float)[..., None]
    w = np.asarray(w, dtype=float)[..., None]
    T_safe = np.where(T > 0, T, 1.0)
    a = 0.5 * (x0 - p0)
    b = (v0 * T_safe - dp) / (2.0 * w * T_safe)
    return a + b, a - b


def state(
    t: ArrayLike,
    x0: ArrayLike,
    v0: ArrayLike,
    p0: ArrayLike,
    dp: ArrayLike,
    T: ArrayLike,
    w: ArrayLike,
) -> tuple[NDArray, NDArray, NDArray]:
    """CoM position [m], velocity [m/s] and acceleration [m/s^2] at time t in [0, T].

    Shapes: x0, v0, p0, dp: (..., d); t, T, w broadcastable to (...,). Returns three (..., d).
    """
    b1, b2 = coefficients(x0, v0, p0, dp, T, w)
    t = np.asarray(t, dtype=float)[..., None]
    T = np.asarray(T, dtype=float)[..., None]
    w = np.asarray(w, dtype=float)[..., None]
    T_safe = np.where(T > 0, T, 1.0)
    ep, em = np.exp(w * t), np.exp(-w * t)
    x = b1 * ep + b2 * em + np.asarray(p0) + np.asarray(dp) * t / T_safe
    v = w * b1 * ep - w * b2 * em + np.asarray(dp) / T_safe
    a = w**2 * (b1 * ep + b2 * em)
    return x, v, a


def end_state(x0, v0, p0, dp, T, w) -> tuple[NDArray, NDArray]:
    """CoM position [m] and velocity [m/s] at the end of the phase (t = T)."""
    x, v, _ = state(T, x0, v0, p0, dp, T, w)
    return x, v


def energy(x0, v0, p0, dp, T, w, axis_weights=None) -> NDArray:
    """Closed-form integral of |x''|^2 over [0, T] [m^2/s^3], summed over the last axis
    (each axis weighted by axis_weights (d,) if given).

    w^4 [b1^2 (e^{2wT} - 1)/(2w) + b2^2 (1 - e^{-2wT})/(2w) + 2 b1 b2 T] per axis.
    """
    b1, b2 = coefficients(x0, v0, p0, dp, T, w)
    T = np.asarray(T, dtype=float)[..., None]
    w = np.asarray(w, dtype=float)[..., None]
    per_axis = w**4 * (
        b1**2 * np.expm1(2 * w * T) / (2 * w)
        - b2**2 * np.expm1(-2 * w * T) / (2 * w)
        + 2 * b1 * b2 * T
    )
    if axis_weights is not None:
        per_axis = per_axis * np.asarray(axis_weights, dtype=float)
    return per_axis.sum(axis=-1)
