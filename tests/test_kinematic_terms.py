"""The planner's kinematic terms against independent references: the leg stretch and the HFE
angle against MuJoCo's forward kinematics of HyQ, the swing's peak speed and path against the
executed swing trajectory."""

from __future__ import annotations

import mujoco
import numpy as np

from locoplan.config import compose_config
from locoplan.control.swing import swing_reference
from locoplan.planning.horizon import (
    SWING_SAMPLES,
    apex_time,
    hfe_angle,
    leg_stretch,
    swing_peak_speed,
    swing_points,
)
from locoplan.robot.model import load_robot


def _random_leg_poses(seed: int, per_leg: int = 20):
    """(robot, leg, q, foot relative to the HAA axis, foot to HFE distance) of random poses of
    HyQ in MuJoCo: the walking workspace (legs pointing down, the foot further from the HAA
    axis than the HFE joint), within 0.6 rad of the nominal posture, inside the ranges; the base
    at the identity, so the trunk frame is the world frame."""
    robot = load_robot(compose_config([]).robot)
    m = mujoco.MjModel.from_xml_path(str(robot.xml_path))
    d = mujoco.MjData(m)
    rng = np.random.default_rng(seed)
    for leg in robot.legs:
        haa = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, f"{leg}_haa_joint")
        hfe = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, f"{leg}_hfe_joint")
        lo, hi = m.jnt_range[[haa, hfe, hfe + 1]].T
        for _ in range(per_leg):
            d.qpos[:] = m.qpos0
            d.qpos[3:7] = [1, 0, 0, 0]
            q = np.clip(robot.nominal_q[leg] + rng.uniform(-0.6, 0.6, 3), lo, hi)
            d.qpos[robot.leg_index[leg].qpos] = q
            mujoco.mj_kinematics(m, d)
            foot = d.site_xpos[robot.leg_index[leg].site]
            yield robot, leg, q, foot - d.xanchor[haa], np.linalg.norm(foot - d.xanchor[hfe])


def test_leg_stretch_is_the_hfe_to_foot_distance_of_mujoco_kinematics():
    for robot, _, _, rel, expected in _random_leg_poses(0):
        got = leg_stretch(rel[None, :2], rel[None, 2], robot.hfe_offset)[0]
        assert abs(got - expected) < 1e-6  # [m]


def test_swing_peak_speed_matches_the_executed_swing():
    rng = np.random.default_rng(1)
    for _ in range(30):
        lift = np.array([0.0, 0.0, rng.uniform(-0.1, 0.1)])
        land = np.array([rng.uniform(0.05, 0.6), rng.uniform(-0.1, 0.1), rng.uniform(-0.15, 0.15)])
        T, step = rng.uniform(0.3, 0.9), 0.1
        apex = max(lift[2], land[2]) + step
        ts = np.linspace(0.0, T, 4001)
        v = np.array([np.linalg.norm(swing_reference(lift, land, apex, T, t)[1]) for t in ts])
        got = float(swing_peak_speed(lift, land, np.array(T), np.array(apex)))
        assert got <= v.max() * (1 + 1e-9)  # the samples are points of the real curve
        assert got >= 0.97 * v.max()  # and 17 of them find its peak within 3 %


def test_hfe_angle_is_the_hfe_joint_of_mujoco_kinematics():
    """The planar inverse kinematics recovers the HFE angle MuJoCo was given (HAA at any angle
    in the walking workspace), with the knee's orientation taken from the nominal posture."""
    for robot, leg, q, rel, _ in _random_leg_poses(2):
        got = hfe_angle(rel[None, :2], rel[None, 2], robot.hfe_offset, robot.thigh,
                        robot.shank, robot.knee_sign[leg])[0]
        assert abs(got - q[1]) < 1e-6, (leg, q)


def test_swing_points_and_speed_follow_the_executed_swing_with_a_moved_apex():
    rng = np.random.default_rng(3)
    for sign in (-1.0, 1.0):
        sa = apex_time(sign, (0.3, 0.7))
        assert sa == (0.3 if sign < 0 else 0.7)  # knee forward: early apex
        for _ in range(10):
            lift = np.array([0.0, 0.0, rng.uniform(-0.1, 0.1)])
            land = np.array([rng.uniform(0.05, 0.6), rng.uniform(-0.1, 0.1),
                             rng.uniform(-0.15, 0.15)])
            T, step = rng.uniform(0.3, 0.9), 0.1
            apex = max(lift[2], land[2]) + step
            pts = swing_points(lift, land, np.array(apex), sa)
            ref = np.array([swing_reference(lift, land, apex, T, s * T, sa)[0]
                            for s in SWING_SAMPLES])
            assert np.abs(pts - ref).max() < 1e-12
            assert abs(pts[:, 2].max() - apex) < 1e-4  # the apex lies between two samples
            ts = np.linspace(0.0, T, 4001)
            v = np.array([np.linalg.norm(swing_reference(lift, land, apex, T, t, sa)[1])
                          for t in ts])
            got = float(swing_peak_speed(lift, land, np.array(T), np.array(apex), sa))
            assert got <= v.max() * (1 + 1e-9)
            # 17 samples miss the vertical peaks at s_apex / 2 and (1 + s_apex) / 2 by up to 7 %
            assert got >= 0.93 * v.max()


def test_swing_hfe_guard_lowers_a_trailing_front_foot_just_enough():
    """A front foot lifted high far behind its hip turns the HFE past its stop; the executor's
    guard lowers that reference until the HFE keeps controller.swing_hfe_margin, no lower, and
    leaves a reference already in range as it is."""
    from locoplan.config import compose_config
    from locoplan.control.executor import PhaseExecutor
    from locoplan.planning.gait import gait_from_config
    from locoplan.robot.model import load_robot

    cfg = compose_config(["terrain=flat"])
    robot = load_robot(cfg.robot)
    feet = {leg: robot.nominal_feet[leg] + [0.0, 0.0, robot.base_height] for leg in robot.legs}
    from locoplan.experiment.trial import Scenario

    hm = Scenario(cfg).heightmap
    ex = PhaseExecutor(robot, hm, gait_from_config(cfg.gait), cfg.controller, feet)
    com, rot = np.array([0.0, 0.0, robot.com_height]), np.eye(3)
    hip = com + robot.hips["lf"] - robot.com_offset
    ex.liftoff = np.array([hip[0] - 0.30, hip[1], robot.foot_radius])
    ex.target = np.array([hip[0] + 0.05, hip[1], robot.foot_radius])
    _lo, hi = ex.hfe_guard["lf"]
    assert hi == robot.hfe_limits["lf"][1] - float(cfg.controller.swing_hfe_margin)
    high = ex.liftoff + [0.05, 0.0, 0.12]  # early in the swing: high and far behind the hip
    assert ex._hfe("lf", high, com, rot) > hi
    q, v = ex._guard_hfe("lf", high, np.array([0.5, 0.0, 0.8]), com, rot)
    np.testing.assert_array_equal(q[:2], high[:2])
    assert ex.liftoff[2] <= q[2] < high[2]
    assert hi - 0.01 <= ex._hfe("lf", q, com, rot) <= hi
    assert v[2] == 0.0 and ex.guarded == 1
    low = ex.liftoff + [0.05, 0.0, 0.01]
    assert ex._hfe("lf", low, com, rot) <= hi
    same, _ = ex._guard_hfe("lf", low, np.zeros(3), com, rot)
    np.testing.assert_array_equal(same, low)
