import numpy as np

from locoplan.control.attitude import (
    AttitudeSpline,
    max_angular_acceleration,
    plane_attitude,
    rotation,
)


def test_flywheel_bounds_for_hyq():
    # paper.md section 2: I ~ diag(4.1, 11.3, 12.5), r = 0.1 m -> ~20 rad/s^2 roll, ~7 pitch.
    acc = max_angular_acceleration(np.diag([4.1, 11.3, 12.5]), 85.0, 0.1)
    np.testing.assert_allclose(acc, [0.1 * 85 * 9.81 / 4.1, 0.1 * 85 * 9.81 / 11.3])
    assert 19 < acc[0] < 22 and 6.5 < acc[1] < 8


def test_plane_attitude_aligns_trunk_z_with_the_normal():
    rng = np.random.default_rng(0)
    for _ in range(10):
        a, b, yaw = rng.uniform(-0.3, 0.3), rng.uniform(-0.3, 0.3), rng.uniform(-1, 1)
        xy = rng.uniform(-0.4, 0.4, (4, 2))
        pts = np.c_[xy, a * xy[:, 0] + b * xy[:, 1] + 0.1]
        roll, pitch = plane_attitude(pts, yaw)
        n = np.array([-a, -b, 1.0]) / np.sqrt(a * a + b * b + 1)
        np.testing.assert_allclose(rotation(roll, pitch, yaw)[:, 2], n, atol=1e-9)


def test_ramp_up_pitches_nose_up():
    # ground rising 10 deg along +x: the trunk pitches by -10 deg (nose up, right-hand rule)
    x = np.array([0.37, 0.37, -0.37, -0.37])
    pts = np.c_[x, [0.3, -0.3, 0.3, -0.3], np.tan(np.radians(10)) * x]
    roll, pitch = plane_attitude(pts)
    assert abs(roll) < 1e-12 and np.isclose(pitch, -np.radians(10))


def test_spline_ends_and_acceleration_bound():
    sp = AttitudeSpline.plan(1.0, 0.5, np.array([0.0, 0.1]), np.array([0.2, 0.0]),
                             np.array([0.05, -0.05]), np.array([20.0, 7.0]))
    th, w, _ = sp(1.0)
    np.testing.assert_allclose(th, [0.0, 0.1])
    np.testing.assert_allclose(w, [0.2, 0.0])
    th, w, _ = sp(1.5)
    np.testing.assert_allclose(th, [0.05, -0.05])
    np.testing.assert_allclose(w, 0.0, atol=1e-12)
    # a target too far for the bound is shortened so that |theta_ddot| <= acc_max throughout
    sp = AttitudeSpline.plan(0.0, 0.3, np.zeros(2), np.zeros(2), np.array([1.0, -1.0]),
                             np.array([20.0, 7.0]))
    acc = np.array([np.abs(sp(t)[2]) for t in np.linspace(0, 0.3, 61)])
    assert (acc <= np.array([20.0, 7.0]) + 1e-9).all()
    assert 0 < sp.theta1[0] < 1.0 and -1.0 < sp.theta1[1] < 0
    # and finite differences agree with the returned rates
    h = 1e-6
    for t in np.linspace(0.01, 0.29, 9):
        fd = (sp(t + h)[0] - sp(t - h)[0]) / (2 * h)
        np.testing.assert_allclose(sp(t)[1], fd, atol=1e-5)
