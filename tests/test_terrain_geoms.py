"""The terrain as exact box geoms (sim.terrain_geoms): rays cast down on a grid meet the
HeightMap's height to a millimetre away from its vertical edges, and within the heights of the
nearby nodes at them; with the key false the scene keeps its single hfield geom."""

import mujoco
import numpy as np
import pytest
from omegaconf import OmegaConf

from locoplan.checks import check_run_config
from locoplan.config import compose_config, with_values
from locoplan.errors import ConfigError
from locoplan.paths import configs_dir
from locoplan.terrain import add_terrain, build_heightmap
from locoplan.terrain.scene import terrain_geoms

WITH_BLOCKS = [("flat", {}), ("gap", {}), ("gap", {"far_side": 0.06, "gap_x": 0.83}),
               ("stairs", {}), ("stairs", {"direction": "down"}),
               ("stairs", {"direction": "up_down"}), ("pallet", {}), ("stepping_stones", {}),
               ("paper_stones", {}), ("paper_stones", {"pos_jitter": 0.02, "yaw_jitter": 0.3}),
               ("step", {}), ("step", {"direction": "down"}), ("hurdle", {}),
               ("gap", {"gap_width": 0.4})]


def built(name, **over):
    c = OmegaConf.merge(OmegaConf.load(configs_dir() / "terrain" / f"{name}.yaml"), over)
    return build_heightmap(c, np.random.default_rng(4))


def scene(hm, geoms):
    spec = mujoco.MjSpec()
    add_terrain(spec, hm, friction=0.7, geoms=geoms)
    m = spec.compile()
    d = mujoco.MjData(m)
    mujoco.mj_forward(m, d)
    return m, d


def ray_down(m, d, x, y, top):
    """Height [m] where a ray straight down from ``top`` first meets a static geom, per point,
    and the geom it meets."""
    gid = np.zeros(1, np.int32)
    z, hit = np.empty(x.size), np.empty(x.size, int)
    down = np.array([0.0, 0.0, -1.0])
    for i, (xi, yi) in enumerate(zip(x, y, strict=True)):
        dist = mujoco.mj_ray(m, d, np.array([xi, yi, top]), down, None, 1, -1, gid)
        z[i], hit[i] = top - dist, gid[0]
    return z, hit


def node_range(hm, x, y, reach):
    """Lowest and highest grid node within ``reach`` cells of each point (a square)."""
    r, (ny, nx) = hm.resolution, hm.shape
    fx, fy = (x - hm.x_min) / r, (y - hm.y_min) / r
    lo, hi = np.full(x.size, np.inf), np.full(x.size, -np.inf)
    for ox in range(-reach, reach + 2):
        for oy in range(-reach, reach + 2):
            ix = np.clip(np.floor(fx).astype(int) + ox, 0, nx - 1)
            iy = np.clip(np.floor(fy).astype(int) + oy, 0, ny - 1)
            lo, hi = np.minimum(lo, hm.z[iy, ix]), np.maximum(hi, hm.z[iy, ix])
    return lo, hi


@pytest.mark.parametrize(("name", "over"), WITH_BLOCKS, ids=[f"{n}{o}" for n, o in WITH_BLOCKS])
def test_rays_on_the_blocks_meet_the_heightmap(name, over):
    hm = built(name, **over)
    assert hm.blocks is not None
    m, d = scene(hm, geoms=True)
    assert m.nhfield == 0 and m.ngeom == len(hm.blocks)
    assert terrain_geoms(m) == frozenset(range(m.ngeom))
    # a grid of points at 0.7 cells, not aligned with the nodes, one cell inside the border
    r = hm.resolution
    gx = np.arange(hm.x_min + r, hm.x_max - r, 0.7 * r) + 0.13 * r
    gy = np.arange(hm.y_min + r, hm.y_max - r, 0.7 * r) + 0.29 * r
    x, y = (a.ravel() for a in np.meshgrid(gx, gy))
    z, hit = ray_down(m, d, x, y, float(hm.z.max()) + 1.0)
    assert np.isin(hit, list(terrain_geoms(m))).all()
    # away from a vertical edge (every node within a cell of the point at one height, so the
    # bilinear map is flat there): the exact ground is the map's height
    lo, hi = node_range(hm, x, y, reach=1)
    flat = lo == hi
    assert flat.mean() > 0.8
    np.testing.assert_allclose(z[flat], hm.height(x[flat], y[flat]), atol=1e-3)
    # at an edge: one of the heights of the nodes around it (an edge out of place by more than
    # a cell would show here)
    assert np.all((z >= lo - 1e-3) & (z <= hi + 1e-3))


def test_blocks_rest_a_ball_on_the_gap_floor_and_carry_the_hfield_flags():
    hm = built("gap")  # gap from x 0.8 to 1.05 m, floor at -0.5
    spec = mujoco.MjSpec()
    body = spec.worldbody.add_body(pos=[0.925, 0.0, 0.3])
    body.add_freejoint()
    body.add_geom(type=mujoco.mjtGeom.mjGEOM_SPHERE, size=[0.05, 0, 0], contype=0,
                  conaffinity=1, mass=1.0, priority=3, friction=[1.5, 0.005, 0.0001])
    add_terrain(spec, hm, friction=0.6, geoms=True)  # priority above the ball's: its mu rules
    m = spec.compile()
    for g in terrain_geoms(m):
        assert (m.geom_contype[g], m.geom_conaffinity[g], m.geom_priority[g]) == (1, 0, 4)
        assert m.geom_friction[g][0] == pytest.approx(0.6)
    d = mujoco.MjData(m)
    for _ in range(1500):
        mujoco.mj_step(m, d)
    assert d.qpos[2] == pytest.approx(-0.5 + 0.05, abs=3e-3)
    assert d.ncon == 1 and d.contact.friction[0][0] == pytest.approx(0.6)


def test_the_ramp_and_a_plain_grid_keep_the_hfield():
    hm = built("ramp")
    assert hm.blocks is None
    m, _ = scene(hm, geoms=True)
    assert m.nhfield == 1 and m.ngeom == 1 and m.geom_type[0] == mujoco.mjtGeom.mjGEOM_HFIELD


@pytest.mark.parametrize("name", ["flat", "paper_stones"])
def test_with_the_key_false_the_scene_is_one_hfield_geom(name):
    from locoplan.robot.model import load_robot
    from locoplan.sim.mujoco_sim import build_model

    cfg = compose_config([f"terrain={name}", "sim.terrain_geoms=false"])
    assert cfg.sim.terrain_geoms is False
    assert compose_config([f"terrain={name}"]).sim.terrain_geoms is True  # the default
    hm = built(name)
    robot = load_robot(cfg.robot)
    m = build_model(robot, hm, 0.001)
    world = [g for g in range(m.ngeom) if m.geom_bodyid[g] == 0]
    assert m.nhfield == 1 and len(world) == 1
    assert m.geom_type[world[0]] == mujoco.mjtGeom.mjGEOM_HFIELD
    assert terrain_geoms(m) == frozenset(world)
    m2 = build_model(robot, hm, 0.001, terrain_geoms=True)
    assert m2.nhfield == 0
    assert len([g for g in range(m2.ngeom) if m2.geom_bodyid[g] == 0]) == len(hm.blocks)


def test_a_non_bool_terrain_geoms_is_named():
    cfg = with_values(compose_config(["terrain=flat"]), **{"sim.terrain_geoms": "yes"})
    with pytest.raises(ConfigError, match=r"sim\.terrain_geoms 'yes': expected true or false"):
        check_run_config(cfg)


def test_the_outcome_monitor_sees_feet_and_a_gap_floor_on_the_blocks():
    """Standing on paper_stones' start platform (the box terrain_1; the geom named terrain is
    the floor) all four feet touch the terrain; put down on the floor, it stepped in a gap."""
    from locoplan.experiment.outcome import OutcomeMonitor, ScoringParams
    from locoplan.experiment.trial import Scenario
    from locoplan.sim.mujoco_sim import Simulation

    cfg = with_values(compose_config(["terrain=paper_stones", "planner=nominal",
                                      "terrain.width=4.0"]), **{"sim.terrain_geoms": True})
    sc = Scenario(cfg)
    sim = Simulation(sc.robot, sc.heightmap, sc.sim, np.random.default_rng(0))
    assert sim.m.nhfield == 0
    sim.reset(np.random.default_rng(0), 0.0, 0.0)
    mon = OutcomeMonitor(sim.m, sc.robot, sc.heightmap, sc.sim, ScoringParams.from_config(cfg),
                         control_dt=0.004)
    sim.step(np.zeros(sim.m.nu), 20)
    assert all(mon.foot_contacts(sim.d).values())
    assert mon.check(sim.d, com_x=0.12) is None
    # the same robot 1 m to the side, over the floor at -0.24 (the platform is 0.8 m wide, the
    # map 4 m)
    sim.d.qpos[1] += 1.0
    sim.d.qpos[2] -= 0.24
    sim.step(np.zeros(sim.m.nu), 20)
    assert all(mon.foot_contacts(sim.d).values())
    assert mon.check(sim.d, com_x=0.12) == "stepped_in_gap"
