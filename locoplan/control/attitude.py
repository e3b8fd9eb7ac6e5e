"""Trunk attitude: roll and pitch follow the plane fitted through the stance feet (paper.md
section 2), as a cubic spline per phase from the current (theta, theta_dot), with the angular
acceleration bounded by the flywheel model.

Flywheel model: a moment I w_dot at the CoM shifts the CMP from the CoP by
Delta = (I w_dot x e_z) / (m g). Keeping the CoP a margin r inside the support polygon therefore
allows |w_dot| up to r m g / I_axis about each horizontal axis (about 20 rad/s^2 in roll and
7 rad/s^2 in pitch for HyQ with r = 0.1 m).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from locoplan.planning import support
from locoplan.planning.cart_table import GRAVITY


def max_angular_acceleration(inertia: NDArray, mass: float, margin: float) -> NDArray:
    """(roll, pitch) bounds [rad/s^2] of the flywheel model for stability margin r [m]."""
    I = np.asarray(inertia, dtype=float)  # noqa: E741 -- the inertia tensor's usual symbol
    return np.array([margin * mass * GRAVITY / I[0, 0], margin * mass * GRAVITY / I[1, 1]])


def plane_attitude(points: NDArray, yaw: float = 0.0) -> NDArray:
    """(roll, pitch) [rad] that align the trunk's z axis with the normal of the plane fitted
    through contact points (n, 3) [m], for a trunk heading yaw [rad]."""
    (a, b), _ = support.fit_plane(points)
    n = np.array([-a, -b, 1.0]) / np.sqrt(a * a + b * b + 1.0)
    c, s = np.cos(yaw), np.sin(yaw)
    nh = np.array([c * n[0] + s * n[1], -s * n[0] + c * n[1], n[2]])  # in the heading frame
    # R = Ry(pitch) Rx(roll): R e_z = (cos r sin p, -sin r, cos r cos p) = nh
    roll = float(np.arcsin(np.clip(-nh[1], -1.0, 1.0)))
    pitch = float(np.arctan2(nh[0], nh[2]))
    return np.array([roll, pitch])


@dataclass(frozen=True)
class AttitudeSpline:
    """Cubic Hermite per axis from (theta0, rate0) to (theta1, 0) over duration T [s]."""

    t0: float
    T: float
    theta0: NDArray
    rate0: NDArray
    theta1: NDArray

    @staticmethod
    def plan(t0: float, T: float, theta0: NDArray, rate0: NDArray, target: NDArray,
             acc_max: NDArray) -> AttitudeSpline:
        """The spline towards target, its end shortened where |theta_ddot| would exceed
        acc_max [rad/s^2] (the rest is left to later phases)."""
        T = max(T, 1e-3)
        th0, w0 = np.asarray(theta0, float), np.asarray(rate0, float)
        d = np.asarray(target, float) - th0
        # theta_ddot of the cubic is linear in time: its extremes are at the ends.
        # a(0) = 6 d / T^2 - 4 w0 / T, a(T) = -6 d / T^2 + 2 w0 / T
        a_lim = np.asarray(acc_max, float)
        for _ in range(2):
            a = np.maximum(np.abs(6 * d / T**2 - 4 * w0 / T), np.abs(-6 * d / T**2 + 2 * w0 / T))
            over = a > a_lim
            if not over.any():
                break
            # largest d (same sign) whose peak acceleration fits, given w0
            d_hi = (a_lim * T**2 + 4 * w0 * T) / 6
            d_lo = (-a_lim * T**2 + 4 * w0 * T) / 6
            d = np.where(over, np.clip(d, d_lo, d_hi), d)
        return AttitudeSpline(t0, T, th0, w0, th0 + d)

    def __call__(self, t: float) -> tuple[NDArray, NDArray, NDArray]:
        """theta [rad], theta_dot [rad/s], theta_ddot [rad/s^2] at absolute time t."""
        T = self.T
        s = min(max((t - self.t0) / T, 0.0), 1.0)
        d = self.theta1 - self.theta0
        h10, h01 = s**3 - 2 * s**2 + s, -2 * s**3 + 3 * s**2
        dh10, dh01 = 3 * s**2 - 4 * s + 1, -6 * s**2 + 6 * s
        ddh10, ddh01 = 6 * s - 4, -12 * s + 6
        th = self.theta0 + self.rate0 * T * h10 + d * h01
        w = self.rate0 * dh10 + d * dh01 / T
        a = self.rate0 * ddh10 / T + d * ddh01 / T**2
        return th, w, a


def rotation(roll: float, pitch: float, yaw: float) -> NDArray:
    """R = Rz(yaw) Ry(pitch) Rx(roll)."""
    cr, sr, cp, sp, cy, sy = (np.cos(roll), np.sin(roll), np.cos(pitch), np.sin(pitch),
                              np.cos(yaw), np.sin(yaw))
    Rz = np.array([[cy, -sy, 0], [sy, cy, 0], [0, 0, 1.0]])
    Ry = np.array([[cp, 0, sp], [0, 1.0, 0], [-sp, 0, cp]])
    Rx = np.array([[1.0, 0, 0], [0, cr, -sr], [0, sr, cr]])
    return Rz @ Ry @ Rx
