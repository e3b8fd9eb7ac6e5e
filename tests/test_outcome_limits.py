"""Scoring as the paper's: torque and joint limits end a trial, shank and knee contacts are
counted, the simulator's friction is the terrain's mu and the controller's cones use it."""

import xml.etree.ElementTree as ET

import mujoco
import numpy as np
import pytest

from locoplan.config import compose_config
from locoplan.control.wbc import WholeBodyController
from locoplan.experiment.outcome import OutcomeMonitor, ScoringParams
from locoplan.experiment.report import FAILURES
from locoplan.experiment.status import TRIAL_REASONS
from locoplan.experiment.trial import Scenario, controller_friction, run_trial
from locoplan.paths import robot_xml
from locoplan.sim.mujoco_sim import Simulation
from locoplan.terrain import HeightMap

DT = 0.004  # [s] control period at the default 250 Hz


@pytest.fixture(scope="module")
def flat():
    cfg = compose_config(["terrain=flat", "planner=nominal"])
    return cfg, Scenario(cfg)


def standing(cfg, sc, hm=None):
    """A simulation standing level on its nominal posture, and a monitor of it."""
    sim = Simulation(sc.robot, hm or sc.heightmap, sc.sim, np.random.default_rng(0))
    sim.reset(np.random.default_rng(0), 0.0, 0.0)  # no initial perturbation
    mon = OutcomeMonitor(sim.m, sc.robot, hm or sc.heightmap, sc.sim,
                         ScoringParams.from_config(cfg),
                         control_dt=DT)
    return sim, mon


def mjcf_ranges():
    """Joint ranges read from hyq.xml's text (not through MuJoCo)."""
    root = ET.parse(robot_xml("hyq")).getroot()
    return {j.get("name"): tuple(map(float, j.get("range").split()))
            for j in root.iter("joint") if j.get("range")}


def test_the_config_tolerances_are_the_documented_defaults(flat):
    cfg, _ = flat
    s = cfg.scoring
    assert (s.torque_tolerance_s, s.joint_range_tolerance, s.joint_speed_limit) == (0.02, 0.01, 12)
    assert cfg.sim.friction == 0.7 and cfg.controller.friction is None
    # every trial reason but success has its column in the report
    assert set(TRIAL_REASONS) - {"reached_goal"} <= set(FAILURES)


@pytest.mark.slow
@pytest.mark.parametrize("mu", [0.7, 0.4])
def test_every_foot_contact_has_the_terrains_friction(mu):
    cfg = compose_config(["terrain=flat", "planner=nominal", f"sim.friction={mu}"])
    sc = Scenario(cfg)
    sim, _ = standing(cfg, sc)
    m, d = sim.m, sim.d
    d.qpos[2] -= 0.003  # 2 mm into the ground: every foot touches
    mujoco.mj_forward(m, d)
    terrain = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, "terrain")
    feet = {mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, f"{leg}_foot") for leg in sc.robot.legs}
    # the robot's own geoms claim MuJoCo's default 1.0: the contact must not take the larger
    assert all(m.geom_friction[g][0] == pytest.approx(1.0) for g in feet)
    touching = set()
    for i in range(d.ncon):
        c = d.contact[i]
        pair = {int(c.geom1), int(c.geom2)}
        if terrain in pair and pair & feet:
            touching |= pair & feet
            assert c.friction[0] == pytest.approx(mu)
    assert touching == feet
    # the controller's cones use the same mu unless configured otherwise
    ctrl = WholeBodyController(sc.robot, m, sc.controller, friction=controller_friction(sc))
    assert ctrl.mu == pytest.approx(mu)
    cfg2 = compose_config(["terrain=flat", "planner=nominal", "controller.friction=0.5"])
    assert controller_friction(Scenario(cfg2)) == 0.5


def test_joint_ranges_are_active_hard_stops(flat):
    cfg, sc = flat
    sim, _ = standing(cfg, sc)
    m, d = sim.m, sim.d
    ranges = mjcf_ranges()
    jid = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, "lf_hfe_joint")
    assert m.jnt_limited[jid] and not m.opt.disableflags & mujoco.mjtDisableBit.mjDSBL_LIMIT
    np.testing.assert_allclose(m.jnt_range[jid], ranges["lf_hfe_joint"])
    d.qpos[2] += 0.5  # in the air: nothing but the stop acts on the joint
    adr = m.jnt_qposadr[jid]
    d.qpos[adr] = ranges["lf_hfe_joint"][1] + 0.05
    mujoco.mj_forward(m, d)
    limit = [i for i in range(d.nefc)
             if d.efc_type[i] == mujoco.mjtConstraint.mjCNSTR_LIMIT_JOINT and d.efc_id[i] == jid]
    assert len(limit) == 1 and d.efc_force[limit[0]] != 0
    for _ in range(50):
        mujoco.mj_step(m, d)
    # pushed back toward its range (a soft constraint: not at once)
    assert d.qpos[adr] - ranges["lf_hfe_joint"][1] < 0.5 * 0.05


def test_a_joint_past_its_range_ends_the_trial_as_joint_limit(flat):
    cfg, sc = flat
    lo, _ = mjcf_ranges()["rh_kfe_joint"]
    sim, mon = standing(cfg, sc)
    adr = sc.robot.leg_index["rh"].qpos[2]
    com_x = float(sc.heightmap.start[0])
    sim.d.qpos[adr] = lo - 0.005  # within the 1 cm tolerance
    mujoco.mj_forward(sim.m, sim.d)
    assert mon.check(sim.d, com_x) is None
    assert mon.summary()["max_joint_range_excess_rad"] == pytest.approx(0.005)
    sim.d.qpos[adr] = lo - 0.02
    mujoco.mj_forward(sim.m, sim.d)
    assert mon.check(sim.d, com_x) == "joint_limit"
    assert "rh_kfe_joint" in mon.detail and f"{lo:.3f}" in mon.detail
    # past the goal in the same tick: still not a success
    assert mon.check(sim.d, sc.heightmap.goal_x + 0.1) == "joint_limit"
    assert mon.summary()["max_joint_range_excess_rad"] == pytest.approx(0.02)


def test_a_joint_beyond_its_speed_limit_ends_the_trial_as_joint_limit(flat):
    cfg, sc = flat
    sim, mon = standing(cfg, sc)
    dof = sc.robot.leg_index["lf"].qvel[1]
    limit = cfg.scoring.joint_speed_limit + cfg.scoring.joint_speed_tolerance
    sim.d.qvel[dof] = limit - 0.1
    assert mon.check(sim.d, 0.0) is None
    sim.d.qvel[dof] = -(limit + 0.1)
    assert mon.check(sim.d, 0.0) == "joint_limit"
    assert "lf_hfe_joint" in mon.detail
    assert mon.summary()["max_joint_speed_radps"] == pytest.approx(limit + 0.1)


def test_a_torque_demand_beyond_the_limit_for_longer_than_the_tolerance(flat):
    cfg, sc = flat
    sim, mon = standing(cfg, sc)
    limit = sc.robot.torque_limit
    a = sc.robot.leg_index["lh"].ctrl[2]
    tau = np.zeros(sim.m.nu)
    tau[a] = -(limit + 1.0)
    ticks = round(cfg.scoring.torque_tolerance_s / DT)  # 20 ms: 5 ticks are allowed
    for _ in range(ticks - 1):
        assert mon.check(sim.d, 0.0, tau) is None
    assert mon.check(sim.d, 0.0, np.zeros(sim.m.nu)) is None  # a break restarts the clock
    for _ in range(ticks):
        assert mon.check(sim.d, 0.0, tau) is None
    assert mon.check(sim.d, 0.0, tau) == "torque_limit"
    assert "lh_kfe_joint" in mon.detail and f"{-(limit + 1):.1f}" in mon.detail
    s = mon.summary()
    assert s["max_demanded_torque_nm"] == pytest.approx(limit + 1.0)
    assert s["max_torque_overrun_s"] == pytest.approx((ticks + 1) * DT)


def test_shank_contacts_count_and_end_the_trial_only_when_they_last(flat):
    cfg, sc = flat
    sim, mon = standing(cfg, sc)
    m, d = sim.m, sim.d
    li = sc.robot.leg_index["lf"]
    d.qpos[li.qpos[1:]] = [0.82, -0.55]  # the stretched front leg lies on the ground
    mujoco.mj_forward(m, d)
    # independently: the lowest point of the shank capsule is below the (flat, z=0) ground
    g = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, "lf_shank")
    radius, half = m.geom_size[g][:2]
    axis = d.geom_xmat[g].reshape(3, 3)[:, 2]
    ends = d.geom_xpos[g] + np.outer([-half, half], axis)
    assert ends[:, 2].min() - radius < 0
    thigh = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, "lf_thigh")
    assert thigh not in set(d.contact.geom1[: d.ncon]) | set(d.contact.geom2[: d.ncon])
    ticks = round(cfg.scoring.shank_contact_tolerance_s / DT)
    for _ in range(ticks):
        assert mon.check(d, 0.0) is None
    assert mon.check(d, 0.0) == "fell" and "lf shank" in mon.detail
    s = mon.summary()
    assert s["shank_contact_ticks"] == ticks + 1 and s["knee_contact_ticks"] == 0
    assert s["first_shank_contact"].startswith("lf shank at")


def test_a_knee_on_a_block_counts_as_a_knee_contact_and_ends_as_fell(flat):
    cfg, sc = flat
    sim, _ = standing(cfg, sc)
    knee = sim.d.xpos[mujoco.mj_name2id(sim.m, mujoco.mjtObj.mjOBJ_BODY, "lf_lowerleg")].copy()
    hm0 = sc.heightmap
    z = hm0.z.copy()
    ix = round((knee[0] - hm0.origin[0]) / hm0.resolution)
    iy = round((knee[1] - hm0.origin[1]) / hm0.resolution)
    z[iy - 1: iy + 2, ix - 1: ix + 2] = knee[2] - 0.01  # a 4 cm block just under the knee
    hm = HeightMap(z=z, resolution=hm0.resolution, origin=hm0.origin, start=hm0.start,
                   goal_x=hm0.goal_x, hole_below=hm0.hole_below)
    sim, mon = standing(cfg, sc, hm)
    assert mon.check(sim.d, 0.0) == "fell" and "lf_thigh" in mon.detail
    assert mon.summary()["knee_contact_ticks"] == 1


@pytest.mark.slow
@pytest.mark.parametrize("margin", ["null", "5.0"])
def test_a_tiny_torque_limit_ends_a_real_trial_as_torque_limit(margin):
    # standing needs about 40 N m at the knees: 20 N m is exceeded from the first tick on
    cfg = compose_config(["terrain=flat", "planner=nominal", "robot.torque_limit=20",
                          f"controller.torque_margin={margin}"])
    res = run_trial(cfg)
    assert res["reason"] == "torque_limit" and not res["success"], res["detail"]
    assert res["max_demanded_torque_nm"] > 20
    if margin == "null":  # the torque-bounded re-solve off: the clipped demand from the start
        assert res["torque_resolves"] == 0
        # it ended on the first tick past the 20 ms tolerance: 6 ticks of 4 ms
        assert res["sim_time_s"] == pytest.approx(6 * DT)
    else:
        # the re-solve bounds the stance joints to 15 N m, and no such forces hold HyQ up: the
        # trunk sinks and the demand passes the limit all the same, a little later
        assert res["torque_resolves"] > 0
        assert 6 * DT < res["sim_time_s"] < 1.0


def test_a_foot_sliding_down_a_gap_wall_is_stepped_in_gap_whatever_hole_below(flat):
    """Issue 14: with hole_below 5 cm above a 35 cm deep gap's floor, a foot 28 cm down the wall
    was not flagged. Scripted: the front-left foot pressed against the wall of a 0.35 m block,
    7 cm above the floor (above hole_below). Planned from the block's top, it slid down a wall;
    planned from the floor, it stands beside one."""
    cfg, sc = flat
    sim, _ = standing(cfg, sc)
    site = sim.d.site_xpos[sc.robot.leg_index["lf"].site].copy()
    hm0, r = sc.heightmap, sc.robot.foot_radius
    res = hm0.resolution
    z = np.zeros(hm0.shape)
    ix = int(np.ceil((site[0] + r + 0.005 - hm0.origin[0]) / res)) + 1  # slope starts ahead
    iy = round((site[1] - hm0.origin[1]) / res)
    z[iy - 5: iy + 6, ix:] = 0.35  # the far side of a gap: a wall ahead of the lf foot only
    hm = HeightMap(z=z, resolution=res, origin=hm0.origin, start=hm0.start, goal_x=hm0.goal_x,
                   hole_below=0.05)
    sim, mon = standing(cfg, sc, hm)
    m, d = sim.m, sim.d
    assert d.ncon == 0  # standing 1 mm above the floor: the wall is ahead of the lf foot
    d.qpos[2] += 0.07  # all feet 7 cm above the floor ...
    d.qpos[0] += 0.04  # ... and the lf foot into the wall
    mujoco.mj_forward(m, d)
    terrain = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, "terrain")
    lf = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, "lf_foot")
    pairs = [{int(d.contact.geom1[i]), int(d.contact.geom2[i])} for i in range(d.ncon)]
    assert pairs and all(p == {terrain, lf} for p in pairs), "only the lf foot touches: the wall"
    zc = d.contact.pos[: d.ncon, 2]
    assert np.all((zc > hm.hole_below) & (zc < 0.35 - cfg.scoring.foot_drop_tolerance))
    assert mon.check(d, 0.0) is None  # without a reference: hole_below alone misses it
    mon.set_foot_reference("lf", 0.0, 0.35)  # lifted off the floor: a foot beside a wall
    assert mon.check(d, 0.0) is None
    mon.set_foot_reference("lf", 0.35, 0.35)  # lifted off and planned on the top: it slid
    assert mon.check(d, 0.0) == "stepped_in_gap"
    assert "lf foot in a gap" in mon.detail and "slid down a wall" in mon.detail
