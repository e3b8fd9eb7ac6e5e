import numpy as np

from locoplan.control.swing import swing_reference


def test_swing_ends_apex_and_smoothness():
    p0, p1 = np.array([0.0, 0.3, 0.02]), np.array([0.35, 0.32, 0.10])
    T, apex = 0.45, 0.20
    for t, want in ((0.0, p0), (T, p1)):
        pos, vel, _ = swing_reference(p0, p1, apex, T, t)
        np.testing.assert_allclose(pos, want, atol=1e-12)
        np.testing.assert_allclose(vel, 0.0, atol=1e-12)
    pos, vel, _ = swing_reference(p0, p1, apex, T, T / 2)
    assert abs(pos[2] - apex) < 1e-12 and abs(vel[2]) < 1e-12
    # velocity is the derivative of position (central differences)
    ts = np.linspace(0.01, T - 0.01, 40)
    h = 1e-6
    for t in ts:
        fd = (swing_reference(p0, p1, apex, T, t + h)[0]
              - swing_reference(p0, p1, apex, T, t - h)[0]) / (2 * h)
        np.testing.assert_allclose(swing_reference(p0, p1, apex, T, t)[1], fd, atol=1e-5)
