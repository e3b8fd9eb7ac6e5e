"""The planner's kinematic terms against independent references: the leg stretch and the HFE
angle against MuJoCo's forward kinematics of HyQ, the swing's peak speed and path against the
executed swing trajectory."""

from __future__ import annotations

from dataclasses import replace

import mujoco
import numpy as np
import pytest

from locoplan.config import compose_config
from locoplan.control.params import ControllerParams
from locoplan.control.swing import swing_reference
from locoplan.planning.horizon import (
    LEG_SAMPLES,
    SWING_SAMPLES,
    apex_time,
    hfe_angle,
    leg_points,
    leg_stretch,
    stance_frame,
    swing_peak_speed,
    swing_points,
    trunk_relative,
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


@pytest.mark.slow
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


@pytest.mark.slow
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

    sc = Scenario(cfg)
    ex = PhaseExecutor(robot, sc.heightmap, gait_from_config(cfg.gait), sc.controller, feet)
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


def _posed(robot, m, d, leg, q, base_pos, pitch):
    """MuJoCo kinematics of HyQ with leg at q, the base at base_pos pitched nose up by pitch."""
    d.qpos[:] = m.qpos0
    d.qpos[:3] = base_pos
    d.qpos[3:7] = [np.cos(-pitch / 2), 0.0, np.sin(-pitch / 2), 0.0]  # about +y: nose down
    d.qpos[robot.leg_index[leg].qpos] = q
    mujoco.mj_kinematics(m, d)


def test_leg_points_put_the_knee_where_mujoco_does_with_the_trunk_pitched():
    """The knee of leg_points (the planner's leg-terrain term) is MuJoCo's KFE joint, along the
    heading and in height, for random leg poses (any HAA) and trunk pitches up to 0.35 rad."""
    robot = load_robot(compose_config([]).robot)
    m = mujoco.MjModel.from_xml_path(str(robot.xml_path))
    d = mujoco.MjData(m)
    rng = np.random.default_rng(4)
    knee = next(k for k, (_, part) in enumerate(LEG_SAMPLES) if part == "thigh")  # pos 1.0
    assert LEG_SAMPLES[knee][0] == 1.0
    checked = 0
    for _, leg, q, _, _ in _random_leg_poses(5, per_leg=10):
        pitch = rng.uniform(-0.35, 0.35)
        _posed(robot, m, d, leg, q, [0.3, 0.1, 0.7], pitch)
        haa = d.xanchor[mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, f"{leg}_haa_joint")]
        kfe = d.xanchor[mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, f"{leg}_kfe_joint")]
        foot = d.site_xpos[robot.leg_index[leg].site].copy()
        rel = d.xmat[robot.trunk_body].reshape(3, 3).T @ (foot - haa)  # trunk frame
        pts = leg_points(rel[None, :2], rel[None, 2], foot[None], np.array([1.0, 0.0]),
                         np.array([pitch]), robot.hfe_offset, robot.thigh, robot.shank,
                         robot.knee_sign[leg])[0]
        assert abs(pts[knee, 0] - kfe[0]) < 1e-6 and abs(pts[knee, 2] - kfe[2]) < 1e-6, leg
        checked += 1
    assert checked == 40


def test_trunk_relative_recovers_the_foot_in_the_pitched_trunks_frame():
    """trunk_relative, from the world foot and the CoM over the ground, gives the foot from its
    HAA axis in the trunk's frame as MuJoCo's kinematics do, to the foot radius taken along the
    trunk's z axis rather than the world's (r sin(pitch), 7 mm at 0.35 rad)."""
    robot = load_robot(compose_config([]).robot)
    m = mujoco.MjModel.from_xml_path(str(robot.xml_path))
    d = mujoco.MjData(m)
    rng = np.random.default_rng(6)
    legs = list(robot.legs)
    for _, leg, q, _, _ in _random_leg_poses(7, per_leg=8):
        pitch, ground = rng.uniform(-0.35, 0.35), rng.uniform(-0.2, 0.3)
        R3 = np.array([[np.cos(pitch), 0, -np.sin(pitch)], [0, 1, 0],
                       [np.sin(pitch), 0, np.cos(pitch)]])  # nose up by pitch
        com = np.array([0.4, -0.1, ground + robot.com_height])
        _posed(robot, m, d, leg, q, com - R3 @ robot.com_offset, pitch)
        haa = d.xanchor[mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, f"{leg}_haa_joint")]
        centre = d.site_xpos[robot.leg_index[leg].site].copy()
        expected = R3.T @ (centre - haa)
        hip = np.array([*(robot.hips[leg][:2] - robot.com_offset[:2]),
                        robot.base_height + robot.hips[leg][2] - robot.foot_radius])
        contact = centre - [0.0, 0.0, robot.foot_radius]
        rel_xy, rel_z = trunk_relative(contact, com[:2], np.array(ground), np.array(pitch), hip,
                                       robot.com_height, np.eye(2))
        tol = robot.foot_radius * abs(np.sin(pitch)) + 1e-6
        assert np.abs(np.array([*rel_xy, rel_z]) - expected).max() <= tol, (leg, legs)


def test_stance_frame_pitch_is_the_executors_attitude_target():
    """The planner's trunk pitch over four feet is the executor's (control/attitude.py
    plane_attitude, nose down positive there), times controller.attitude_follow."""
    from locoplan.control.attitude import plane_attitude

    rng = np.random.default_rng(8)
    for _ in range(20):
        feet = np.array([[0.37, 0.3, 0], [-0.37, 0.3, 0], [-0.37, -0.3, 0], [0.37, -0.3, 0]])
        feet = feet + rng.uniform(-0.1, 0.1, (4, 3))
        feet[:, 2] += rng.uniform(-0.2, 0.2, 4)
        yaw = rng.uniform(-1, 1)
        heading = np.array([np.cos(yaw), np.sin(yaw)])
        for follow in (1.0, 0.5):
            _, pitch = stance_frame(feet, np.zeros(2), heading, follow)
            assert abs(pitch - follow * -plane_attitude(feet, yaw)[1]) < 1e-9


def test_swing_shape_clears_a_riser_just_ahead_of_the_foot_and_leaves_flat_swings_alone():
    """A front foot 9 cm before a 14 cm riser, stepping onto it: the executed swing (control/
    swing.py, sampled densely) keeps its sole controller.swing_clearance over the terrain
    dilated by the foot radius, wherever it is above neither end (the riser, not the ground it
    leaves or the step it lands on); the default late apex (a front leg's) would not. On flat
    ground the swing is the default one (step_height at the leg's apex time)."""
    from locoplan.planning.horizon import SwingShape, swing_shape
    from locoplan.terrain.heightmap import HeightMap

    cfg = compose_config([])
    robot = load_robot(cfg.robot)
    res = 0.01
    xs = np.arange(0.0, 1.6, res)
    z = np.where(xs >= 0.80, 0.14, 0.0)[None, :].repeat(60, axis=0)
    hm = HeightMap(z, res, origin=(0.0, -0.3))
    ground = hm.dilated(robot.foot_radius)
    sign = robot.knee_sign["lf"]
    shape = SwingShape.from_config(ControllerParams.from_config(cfg, cfg.sim.dt),
                                   np.array([sign] * 4), robot.foot_radius)
    s_def = shape.apex_s[0]
    lift, land = np.array([0.71, 0.0, 0.0]), np.array([1.10, 0.0, 0.14])
    step = float(cfg.gait.step_height)

    def worst(apex, s_apex):
        T, lo = 0.45, np.inf
        for t in np.linspace(0.0, T, 2001):
            p = swing_reference(lift, land, float(apex), T, t, float(s_apex))[0]
            g = float(ground.height(p[0], p[1]))
            rising = t / T < s_apex
            if g > (lift[2] if rising else land[2]) + 0.005:  # an obstacle here
                lo = min(lo, p[2] - g)
        return lo

    apex, s_apex = swing_shape(lift, land, ground.height, step, s_def, shape)
    assert worst(max(lift[2], land[2]) + step, s_def) < 0.0  # the default meets the riser
    assert worst(apex, s_apex) >= shape.clearance - 2e-3  # 17 samples of a dense check
    flat = np.array([1.0, 0.0, 0.14]), np.array([1.3, 0.0, 0.14])
    a2, s2 = swing_shape(*flat, ground.height, step, s_def, shape)
    assert float(a2) == 0.14 + step and float(s2) == s_def


def test_an_unknown_cost_weight_is_refused_with_its_key():
    import pytest

    from locoplan.errors import ConfigError
    from locoplan.planning.rollout import build

    with pytest.raises(ConfigError, match=r"planner\.weights\.velocty"):
        build(compose_config(["+planner.weights.velocty=1.0"]))


@pytest.mark.parametrize("leg", ["lh", "rh", "lf", "rf"])
def test_the_leg_term_sees_a_riser_edge_that_crosses_the_shank_between_its_points(leg):
    """A foot on the ground by a 10 cm riser, the trunk at its nominal height: a hind foot
    before a step up (its knee points forward), a front foot after a step down (its knee points
    back). For every riser position where the shank capsule (its axis sampled every 2 mm from
    the foot centre to the knee, radius robot.shank_radius) cuts the riser's edge by more than
    5 mm, the planner's leg term (HorizonModel._legs: the LEG_SAMPLES on the terrain dilated by
    leg_ground_radius, each held its capsule's radius plus planner.leg_clearance above it:
    vertically, so a graze of a sloped shank within the margin may pass) is > 0. With the
    shank's points at its thirds on the bare map, a hind foot 11 cm before a riser rested its
    shank on the edge while the term said 0 (a trial on terrain=step fell)."""
    from omegaconf import OmegaConf

    from locoplan.planning.horizon import CCW
    from locoplan.planning.rollout import build
    from locoplan.terrain import build_heightmap

    i = CCW.index(leg)
    hind = leg[1] == "h"
    cfg = compose_config(["terrain=step", "terrain.height=0.1",
                          f"terrain.direction={'up' if hind else 'down'}"])
    robot, _hm, _cm, planner, _gait, _ = build(cfg)
    model = planner.model
    seen = 0
    for d in np.arange(0.04, 0.30, 0.01):  # the riser's distance ahead of (hind) or behind the foot
        step_x = 0.6 + d if hind else 0.6 - d
        terrain = {**OmegaConf.to_container(cfg.terrain), "step_x": float(step_x)}
        model.set_map(build_heightmap(terrain, np.random.default_rng(0)))
        z_foot = 0.0 if hind else -0.1
        foot = np.array([0.6, 0.32 if leg[0] == "l" else -0.32, z_foot])
        com = np.array([0.6 - model.hips_rel[i][0], 0.0])  # the hip over the foot
        R = np.eye(2)
        ground = np.full(1, z_foot)
        _ex, _stretch, dip = model._legs(foot[None], com[None], ground, np.zeros(1), i, R)
        # the exact capsule: the knee from leg_points, the axis from the foot centre to it
        centre = foot + [0, 0, robot.foot_radius]
        rel_xy, rel_z = trunk_relative(centre, com, ground[0], np.zeros(()), model.hips_rel[i],
                                       model.h_nom, R)
        pts = leg_points(rel_xy, rel_z, centre, R[:, 0], 0.0, model.hfe_offset, model.thigh,
                         model.shank, model.knee_sign[i])
        knee = pts[next(k for k, (p, _) in enumerate(LEG_SAMPLES) if p == 1.0)]
        s = np.linspace(0.0, 1.0, 176)[:, None]
        axis = centre * (1 - s) + knee * s
        top = z_foot + 0.1  # the riser's top edge at (step_x, top) in the x-z plane
        gap = np.hypot(axis[:, 0] - step_x, axis[:, 2] - top).min()
        higher = (axis[:, 0] >= step_x) if hind else (axis[:, 0] <= step_x)
        if gap < robot.shank_radius - 0.005 or (higher & (axis[:, 2] < top)).any():
            seen += 1
            assert float(dip[0]) > 0.0, (leg, step_x)
    assert seen >= 3  # the poses above do cut the edge


@pytest.mark.slow
def test_on_a_noisy_map_a_swing_ignores_the_noise_but_still_clears_a_hurdle():
    """The truth is flat ground and then a 10 cm hurdle; the map the planner reads carries 2 cm
    of per-cell noise (HeightMap.noise_std, as errors.map makes it). Across 200 seeded noise
    draws, a flat swing read with the map's uncertainty keeps the nominal apex (step_height over
    its ends: in the median draw exactly, in 95 % within 5 mm) where one read as exact rises by
    the noise's highest cell (3 cm in the median draw); a swing over the hurdle still clears the
    hurdle's true top in every draw."""
    from locoplan.planning.horizon import SwingShape, swing_shape
    from locoplan.terrain.heightmap import HeightMap

    cfg = compose_config([])
    robot = load_robot(cfg.robot)
    res, sigma = 0.02, 0.02
    xs = np.arange(0.0, 1.6, res)
    truth = np.where((xs >= 1.0) & (xs < 1.06), 0.10, 0.0)[None, :].repeat(40, axis=0)
    shape = SwingShape.from_config(ControllerParams.from_config(cfg, cfg.sim.dt),
                                   np.array([robot.knee_sign["lh"]] * 4), robot.foot_radius)
    assert shape.noise_sigmas > 0
    s_def, step = shape.apex_s[0], float(cfg.gait.step_height)
    rng = np.random.default_rng(3)
    rise_known, rise_ignorant, over = [], [], []
    for _ in range(200):
        noisy = truth + sigma * rng.standard_normal(truth.shape)
        known = HeightMap(noisy, res, origin=(0.0, -0.4), noise_std=sigma)
        ignorant = HeightMap(noisy, res, origin=(0.0, -0.4))
        lift = np.array([0.20, 0.0, float(known.height(0.20, 0.0))])
        land = np.array([0.56, 0.0, float(known.height(0.56, 0.0))])
        for hm, out in ((known, rise_known), (ignorant, rise_ignorant)):
            apex, _ = swing_shape(lift, land, hm.dilated(robot.foot_radius).height, step, s_def,
                                  shape, hm.noise_std)
            out.append(float(apex) - max(lift[2], land[2]) - step)
        lift2 = np.array([0.80, 0.0, float(known.height(0.80, 0.0))])
        land2 = np.array([1.20, 0.0, float(known.height(1.20, 0.0))])
        apex, s_apex = swing_shape(lift2, land2, known.dilated(robot.foot_radius).height, step,
                                   s_def, shape, known.noise_std)
        p = np.array([swing_reference(lift2, land2, float(apex), 0.45, t, float(s_apex))[0]
                      for t in np.linspace(0.0, 0.45, 401)])
        on = (p[:, 0] >= 1.0 - robot.foot_radius) & (p[:, 0] < 1.06 + robot.foot_radius)
        over.append(float(p[on, 2].min()) - 0.10)  # the sole's height over the true hurdle top
    assert np.median(rise_ignorant) > 0.03  # read as exact, the noise raises the swing
    assert np.median(rise_known) == 0.0  # read with its uncertainty, it does not (mostly)
    assert np.percentile(rise_known, 95) < 0.005
    assert min(over) > 0.0  # the hurdle is still cleared in every draw


def test_stance_reach_guard_lowers_the_trunk_just_enough_for_a_foot_left_below():
    """A hind foot left 25 cm behind and 20 cm below its nominal place (a tread lower): the
    executor lowers the trunk's height reference until that foot is controller.stance_reach
    from its HFE joint, as MuJoCo puts the joint (the base posed at the lowered reference, HAA
    at 0: the foot in the leg's plane), no lower; with every foot in its nominal place it lowers
    nothing, and it rises back at most stance_rise_rate."""
    from locoplan.control.executor import PhaseExecutor
    from locoplan.experiment.trial import Scenario
    from locoplan.planning.gait import gait_from_config

    cfg = compose_config(["terrain=flat"])
    robot = load_robot(cfg.robot)
    feet = {leg: robot.nominal_feet[leg] + [0.0, 0.0, robot.base_height] for leg in robot.legs}
    sc = Scenario(cfg)
    ex = PhaseExecutor(robot, sc.heightmap, gait_from_config(cfg.gait), sc.controller, feet)
    lim, rate = float(cfg.controller.stance_reach), float(cfg.controller.stance_rise_rate)
    com, rot = np.array([0.0, 0.0, robot.com_height]), np.eye(3)
    assert ex._stance_drop(0.0, com, rot, None) == 0.0 and ex.lowered == 0
    hip = com + robot.hips["lh"] - robot.com_offset
    ex.feet["lh"] = np.array([hip[0] - 0.25, hip[1], robot.foot_radius - 0.20])
    drop = ex._stance_drop(0.0, com, rot, None)
    assert 0.0 < drop < 0.2 and ex.lowered == 1
    m = mujoco.MjModel.from_xml_path(str(robot.xml_path))
    d = mujoco.MjData(m)
    d.qpos[:] = m.qpos0
    d.qpos[:3] = com - robot.com_offset - [0.0, 0.0, drop]
    d.qpos[3:7] = [1.0, 0.0, 0.0, 0.0]
    d.qpos[robot.leg_index["lh"].qpos] = [0.0, -0.75, 1.5]
    mujoco.mj_kinematics(m, d)
    hfe = d.xanchor[mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, "lh_hfe_joint")]
    assert abs(np.linalg.norm(ex.feet["lh"] - hfe) - lim) < 1e-3
    # the foot steps back to its place: the trunk rises back, at most rate x dt
    ex.feet["lh"] = feet["lh"]
    assert ex._stance_drop(0.1, com, rot, None) == pytest.approx(drop - rate * 0.1)
    assert ex._stance_drop(10.0, com, rot, None) == 0.0


def test_the_swing_contact_state_machine_lifts_lands_retries_and_reaches():
    """The executor's touch-down rules (control/executor.py, what the trial loop asks it each
    tick): a foot still on the ground at lift-off is no hit; once it has left the ground a hit
    before controller.early_touchdown of the swing is a step reflex (higher, retried), a hit
    after it a landing (a stance foot from then on); at the phase end a foot not down keeps
    reaching for controller.late_reach_time, once."""
    from locoplan.config import compose_config
    from locoplan.control.executor import PhaseExecutor
    from locoplan.planning.gait import gait_from_config
    from locoplan.planning.plan import Phase
    from locoplan.robot.model import load_robot
    from locoplan.scenario import Scenario

    cfg = compose_config(["terrain=flat"])
    robot = load_robot(cfg.robot)
    sc = Scenario(cfg)
    feet = {leg: robot.nominal_feet[leg] + [0.3, 0.0, robot.base_height] for leg in robot.legs}
    ex = PhaseExecutor(robot, sc.heightmap, gait_from_config(cfg.gait), sc.controller, feet)
    stance = {k: v - [0, 0, robot.foot_radius] for k, v in feet.items()}
    z = np.zeros(2)
    ph = Phase(index=0, swing_leg="lh", t_start=10.0, duration=0.5, com0=np.array([0.3, 0.0]),
               vel0=z, cop0=np.array([0.3, 0.0]), cop_shift=z, height=robot.com_height,
               foothold=stance["lh"] + [0.1, 0.0, 0.0], stance=stance)
    ex.start_phase(ph, None)
    frac = sc.controller.early_touchdown
    foot = feet["lh"].copy()
    assert not ex.observe_swing(10.01, True, foot)  # still on the ground as it lifts: no hit
    assert ex.reflexes == 0 and not ex.airborne
    assert not ex.observe_swing(10.05, False, foot + [0.01, 0, 0.03]) and ex.airborne
    apex = ex.apex
    t_hit = 10.0 + 0.5 * frac * 0.5  # halfway to the landing window
    assert not ex.observe_swing(t_hit, True, foot + [0.02, 0, 0.02])
    assert ex.reflexes == 1 and ex.apex > apex and not ex.airborne  # higher, retried
    assert ex.touched_at is None
    t_land = 10.0 + 0.5 * frac + 0.01
    down = foot + [0.1, 0.0, 0.0]
    assert ex.observe_swing(t_land, True, down)  # past the window: it has landed
    assert ex.touched_at == t_land
    np.testing.assert_array_equal(ex.feet["lh"], down)
    assert not ex.observe_swing(t_land + 0.01, False, down + [0, 0, 0.05])  # landed stays
    assert ex.end_or_reach(10.5) is None  # down already: the phase ends

    ex.start_phase(replace(ph, t_start=11.0), None)  # this swing is not down at its end
    reach = sc.controller.late_reach_time
    assert ex.end_or_reach(11.5) == pytest.approx(11.5 + reach) and ex.reaching
    assert ex.end_or_reach(11.5 + reach) is None and not ex.reaching  # once
