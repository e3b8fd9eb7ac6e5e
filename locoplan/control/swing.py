"""Swing-foot trajectories: quintic in x/y, z rising to an apex and back (paper.md section 7).

All functions take the normalized time s = t / T in [0, 1] and return position [m], velocity
[m/s] and acceleration [m/s^2] of the foot centre.
"""

from __future__ import annotations

from numpy.typing import NDArray


def quintic(s: float) -> tuple[float, float, float]:
    """Rest-to-rest blend 10s^3 - 15s^4 + 6s^5 and its first two derivatives in s."""
    s = min(max(s, 0.0), 1.0)
    return (
        s**3 * (10 - 15 * s + 6 * s * s),
        30 * s * s * (1 - s) ** 2,
        60 * s * (1 - s) * (1 - 2 * s),
    )


def swing_reference(
    p0: NDArray, p1: NDArray, apex: float, T: float, t: float, s_apex: float = 0.5
) -> tuple[NDArray, NDArray, NDArray]:
    """Foot position, velocity, acceleration at time t in [0, T] of a swing from p0 to p1 [m].

    apex [m]: absolute height of the foot centre at the normalized time s_apex (rest at the
    apex, a z-quintic before and one after); x/y follow one quintic over the whole swing.
    """
    T = max(T, 1e-3)
    s = min(max(t / T, 0.0), 1.0)
    b, db, ddb = quintic(s)
    pos = p0 + (p1 - p0) * b
    vel = (p1 - p0) * db / T
    acc = (p1 - p0) * ddb / T**2
    if s < s_apex:
        k = 1.0 / s_apex
        zb, dzb, ddzb = quintic(s * k)
        z0, z1 = p0[2], apex
    else:
        k = 1.0 / (1.0 - s_apex)
        zb, dzb, ddzb = quintic((s - s_apex) * k)
        z0, z1 = apex, p1[2]
    pos[2] = z0 + (z1 - z0) * zb
    vel[2] = (z1 - z0) * dzb * k / T
    acc[2] = (z1 - z0) * ddzb * k * k / T**2
    return pos, vel, acc
