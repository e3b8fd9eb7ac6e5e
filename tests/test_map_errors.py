"""errors.map (locoplan/perturb/map.py): each error model against its configuration, the
rebuild schedule, determinism, and the truth left to the simulator."""

import json
import math

import cv2
import numpy as np
import pytest
import yaml
from omegaconf import OmegaConf

from locoplan.config import compose_config
from locoplan.control.params import ControllerParams
from locoplan.errors import ConfigError
from locoplan.paths import configs_dir
from locoplan.perturb.map import INPAINT_RADIUS, MapErrors, PerceivedMap, missing_mask
from locoplan.terrain import CostMap, HeightMap

RES = 0.02
COSTMAP = OmegaConf.load(configs_dir() / "config.yaml").costmap


def grid(fn, x=(-1.0, 2.0), y=(-1.0, 1.0)) -> HeightMap:
    """A HeightMap of z = fn(X, Y) on a 2 cm grid, start at the origin."""
    xs = np.arange(x[0], x[1] + 1e-9, RES)
    ys = np.arange(y[0], y[1] + 1e-9, RES)
    X, Y = np.meshgrid(xs, ys)
    return HeightMap(z=fn(X, Y), resolution=RES, origin=(x[0], y[0]), goal_x=1.5, name="test")


def perceived(hm: HeightMap, seed: int = 0, **errors) -> PerceivedMap:
    return PerceivedMap(hm, CostMap(hm, COSTMAP, 0.02), MapErrors(**errors), COSTMAP, 0.02, seed)


def flat() -> HeightMap:
    return grid(lambda X, Y: np.zeros_like(X))


def step_x(at: float = 1.0, h: float = 0.1) -> HeightMap:
    return grid(lambda X, Y: np.where(X >= at - 1e-9, h, 0.0))


def edge_x(hm: HeightMap, row: int) -> float:
    """x [m] of the first node of a row at least half way up the step."""
    z = hm.z[row]
    return float(hm.xs()[np.argmax(z >= 0.5 * (z.min() + z.max()))])


def test_shipped_none_lists_every_model_off():
    """configs/errors/none.yaml's map block has every key, at MapErrors' off values, and the
    shipped scenario's perceived map is the true one itself."""
    block = yaml.safe_load((configs_dir() / "errors" / "none.yaml").read_text())["map"]
    assert MapErrors.from_config(block) == MapErrors()
    assert set(block) == set(MapErrors.__dataclass_fields__)
    from locoplan.experiment.trial import Scenario

    sc = Scenario(compose_config(["terrain=flat"]))
    assert sc.map.heightmap is sc.heightmap and sc.map.costmap is sc.costmap
    assert sc.planner.hm is sc.heightmap
    assert not sc.map.observe(np.array([0.3, 0.0])) and sc.map.heightmap is sc.heightmap


def test_noise_mean_and_spread_match_sigma_and_redraw_at_rebuilds():
    sigma = 0.015
    pm = perceived(flat(), noise_std=sigma)
    z = pm.heightmap.z.ravel()
    n = z.size
    assert abs(z.mean()) < 4 * sigma / math.sqrt(n)
    assert abs(z.std() / sigma - 1) < 4 / math.sqrt(2 * n)
    assert pm.observe(np.zeros(2))  # a rebuild: a new scan, new noise
    z2 = pm.heightmap.z.ravel()
    assert abs(np.corrcoef(z, z2)[0, 1]) < 4 / math.sqrt(n)
    assert abs(z2.std() / sigma - 1) < 4 / math.sqrt(2 * n)
    kept = perceived(flat(), noise_std=sigma, rebuild_every=0)
    z0 = kept.heightmap.z.copy()
    assert not kept.observe(np.zeros(2)) and np.array_equal(kept.heightmap.z, z0)


def test_offset_moves_a_step_edge_by_dx_dy_and_raises_it_by_dz():
    hm = step_x(1.0)
    pm = perceived(hm, offset_x=0.06, offset_z=0.02)
    row = hm.shape[0] // 2
    assert edge_x(hm, row) == pytest.approx(1.0)
    assert edge_x(pm.heightmap, row) == pytest.approx(1.06)
    assert pm.heightmap.z.min() == pytest.approx(0.02)
    assert pm.heightmap.z.max() == pytest.approx(0.12)
    assert pm.costmap is not pm.true_costmap  # the cost map follows the perceived heights
    def peak_x(cm):
        return float(cm.heightmap.xs()[np.argmax(cm.total[row])])

    assert peak_x(pm.costmap) == pytest.approx(peak_x(pm.true_costmap) + 0.06)
    # along y, on a step across y
    hy = grid(lambda X, Y: np.where(Y >= 0.2 - 1e-9, 0.1, 0.0))
    py = perceived(hy, offset_y=-0.04)
    col = hy.shape[1] // 2
    ys = hy.ys()
    assert float(ys[np.argmax(py.heightmap.z[:, col] >= 0.05)]) == pytest.approx(0.16)


def blob_centre(hm: HeightMap) -> np.ndarray:
    X, Y = np.meshgrid(hm.xs(), hm.ys())
    w = hm.z
    return np.array([(X * w).sum() / w.sum(), (Y * w).sum() / w.sum()])


def test_yaw_turns_a_pattern_about_the_start():
    q = np.array([0.6, 0.1])
    hm = grid(lambda X, Y: ((abs(X - q[0]) < 0.11) & (abs(Y - q[1]) < 0.07)).astype(float) * 0.1)
    yaw = 0.5
    pm = perceived(hm, offset_yaw=yaw)
    c, s = math.cos(yaw), math.sin(yaw)
    want = np.array([[c, -s], [s, c]]) @ q  # the start is the origin
    assert np.linalg.norm(blob_centre(hm) - q) < 0.25 * RES
    assert np.linalg.norm(blob_centre(pm.heightmap) - want) < 0.5 * RES
    # the pattern turned: its long side (x) now points along yaw
    z = pm.heightmap.z > 0.05
    X, Y = np.meshgrid(hm.xs(), hm.ys())
    pts = np.column_stack([X[z], Y[z]])
    evals, evecs = np.linalg.eigh(np.cov(pts.T))
    axis = evecs[:, np.argmax(evals)]
    assert abs(abs(axis @ [c, s]) - 1) < 0.01


def test_seeded_offset_has_the_configured_length_in_a_seeded_direction():
    q = np.array([0.6, 0.0])
    hm = grid(lambda X, Y: (np.hypot(X - q[0], Y - q[1]) < 0.105).astype(float) * 0.1)
    assert np.linalg.norm(blob_centre(hm) - q) < 1e-9
    shifts = []
    for seed in (0, 1, 2):
        pm = perceived(hm, seed=seed, offset_xy=0.04)
        dx, dy, dz, dyaw = pm.transform()
        assert math.hypot(dx, dy) == pytest.approx(0.04) and dz == 0 and dyaw == 0
        assert np.linalg.norm(blob_centre(pm.heightmap) - q - [dx, dy]) < 0.1 * RES
        shifts.append((dx, dy))
    assert len({np.round(s, 6).tobytes() for s in shifts}) == 3


def test_drift_grows_linearly_with_the_distance_walked():
    hm = step_x(1.0)
    pm = perceived(hm, drift_x=0.04, drift_z=0.01, drift_yaw=0.0)
    row = hm.shape[0] // 2
    # walk 0.5 m along x, then 0.25 m sideways and back: path length 1.0 m
    for xy, walked in (((0.0, 0.0), 0.0), ((0.5, 0.0), 0.5), ((0.5, 0.25), 0.75),
                       ((0.5, 0.0), 1.0)):
        assert pm.observe(np.array(xy))
        assert pm.distance == pytest.approx(walked)
        dx, _, dz, _ = pm.transform()
        assert dx == pytest.approx(0.04 * walked) and dz == pytest.approx(0.01 * walked)
        assert pm.heightmap.z.min() == pytest.approx(0.01 * walked)
    assert edge_x(pm.heightmap, row) == pytest.approx(1.04)  # 2 cells after 1 m
    assert pm.summary()["map_offset_x_m"] == pytest.approx(0.04)


@pytest.mark.parametrize("fraction, patch", [(0.05, 0.1), (0.3, 0.06), (0.6, 0.2)])
def test_missing_patches_cover_the_configured_fraction(fraction, patch):
    shape = (101, 151)
    mask = missing_mask(shape, RES, fraction, patch, np.random.default_rng(4))
    k = round(patch / RES)
    n = shape[0] * shape[1]
    assert fraction <= mask.mean() < fraction + k * k / n  # the last patch may overshoot
    # square patches of k cells: every missing cell (off the border strip, where patches are
    # cut) is in some k x k all-missing square
    full = cv2.erode(mask.astype(np.uint8), np.ones((k, k), np.uint8), anchor=(0, 0),
                     borderType=cv2.BORDER_CONSTANT, borderValue=0)
    cover = cv2.dilate(full, np.ones((k, k), np.uint8), anchor=(k - 1, k - 1),
                       borderType=cv2.BORDER_CONSTANT, borderValue=0).astype(bool)
    inner = np.zeros(shape, dtype=bool)
    inner[k:-k, k:-k] = True
    assert not (mask & ~cover & inner).any()


def test_missing_cells_are_filled_within_their_neighbours_range():
    hm = grid(lambda X, Y: 0.1 * X + 0.05 * np.sin(3 * Y) + np.where(X > 0.8, 0.08, 0.0))
    pm = perceived(hm, missing_fraction=0.2, missing_patch=0.12)
    miss = pm.missing
    assert 0.2 <= miss.mean() < 0.25
    z = pm.heightmap.z
    assert np.array_equal(z[~miss], hm.z[~miss])  # only the missing cells change
    r = INPAINT_RADIUS
    n, labels = cv2.connectedComponents(miss.astype(np.uint8), connectivity=8)
    for i in range(1, n):
        blob = labels == i
        near = cv2.dilate(blob.astype(np.uint8), np.ones((2 * r + 1, 2 * r + 1), np.uint8))
        ring = near.astype(bool) & ~miss  # the known cells within the inpainting radius
        lo, hi = hm.z[ring].min(), hm.z[ring].max()
        assert lo - 1e-6 <= z[blob].min() and z[blob].max() <= hi + 1e-6, i
    # a level map stays level: the fill is exact (OpenCV's Telea is 1.4 units off here)
    lv = perceived(grid(lambda X, Y: np.full_like(X, -0.08)), missing_fraction=0.3)
    assert np.abs(lv.heightmap.z + 0.08).max() < 1e-6


def test_rebuild_every_k_within_a_range():
    hm = grid(lambda X, Y: 0.1 * X)  # a ramp: z tells where a cell is
    pm = perceived(hm, rebuild_every=2, range=0.4, noise_std=0.005)
    X, Y = np.meshgrid(hm.xs(), hm.ys())
    near0 = np.hypot(X, Y) <= 0.4
    z0 = pm.heightmap.z.copy()
    assert np.abs(z0[near0] - hm.z[near0]).max() < 6 * 0.005  # seen: the truth plus noise
    start_h = z0[~near0]  # never seen: flat, at the height the first build saw under the robot
    assert np.ptp(start_h) == 0 and abs(start_h[0]) < 6 * 0.005
    assert pm.observe(np.array([0.0, 0.0]))  # replan 0: rebuilt
    z1 = pm.heightmap.z.copy()
    assert not pm.observe(np.array([0.3, 0.0]))  # replan 1: not due
    assert np.array_equal(pm.heightmap.z, z1)
    assert pm.observe(np.array([0.6, 0.0]))  # replan 2: rebuilt around x = 0.6
    z2 = pm.heightmap.z
    near2 = np.hypot(X - 0.6, Y) <= 0.4
    assert np.abs(z2[near2] - hm.z[near2]).max() < 6 * 0.005
    assert not np.array_equal(z2[near2], z1[near2])  # a new scan
    kept = near0 & ~near2
    assert kept.any() and np.array_equal(z2[kept], z1[kept])  # out of range: as last seen
    never = ~near0 & ~near2
    assert np.array_equal(z2[never], z1[never]) and np.ptp(z2[never]) == 0
    assert pm.rebuilds == 2 and pm.summary()["map_rebuilds"] == 2


ALL_ON = {"noise_std": 0.01, "offset_x": 0.01, "offset_y": -0.02, "offset_z": 0.005,
          "offset_yaw": 0.02, "offset_xy": 0.02, "drift_x": 0.01, "drift_y": 0.01,
          "drift_z": 0.002, "drift_yaw": 0.01, "drift_xy": 0.02, "missing_fraction": 0.1,
          "missing_patch": 0.08, "rebuild_every": 2, "range": 1.0}


def walk(seed: int) -> tuple[np.ndarray, dict]:
    hm = step_x(0.7)
    pm = perceived(hm, seed=seed, **ALL_ON)
    for x in np.linspace(0.0, 0.8, 6):
        pm.observe(np.array([x, 0.01 * x]))
    numbers = {k: v for k, v in pm.summary().items() if not k.endswith("_ms_p50")}  # wall time
    return pm.heightmap.z.copy(), numbers


def test_same_seed_same_map_with_every_model_on():
    za, sa = walk(5)
    zb, sb = walk(5)
    zc, sc = walk(6)
    assert np.array_equal(za, zb) and sa == sb
    assert not np.array_equal(za, zc) and sa != sc
    assert sa["map_rebuilds"] == 3 and sa["map_error_rms_m"] > 0.01


@pytest.mark.slow
def test_the_simulator_keeps_the_true_terrain():
    """Simulation's hfield (and the outcome monitor's map) is the same with and without map
    errors; only the planner's map differs."""
    from locoplan.experiment.trial import Scenario
    from locoplan.sim.mujoco_sim import Simulation

    def hfield(overrides):
        cfg = compose_config(["terrain=paper_stones", *overrides])
        sc = Scenario(cfg)
        sim = Simulation(sc.robot, sc.heightmap, sc.sim, np.random.default_rng(0))
        return sc, np.array(sim.m.hfield_data), np.array(sim.m.hfield_size)

    sc0, d0, s0 = hfield([])
    sc1, d1, s1 = hfield(["errors=map_offset_noise", "errors.map.offset_z=0.03"])
    assert np.array_equal(d0, d1) and np.array_equal(s0, s1)
    assert np.array_equal(sc0.heightmap.z, sc1.heightmap.z)
    assert sc1.planner.hm is sc1.map.heightmap and sc1.planner.cm is sc1.map.costmap
    assert not np.array_equal(sc1.planner.hm.z, sc1.heightmap.z)


@pytest.mark.parametrize("override, needle", [
    ("errors.map.noise_std=-0.01", "errors.map.noise_std"),
    ("errors.map.rebuild_every=1.5", "errors.map.rebuild_every"),
    ("errors.map.missing_fraction=0.95", "errors.map.missing_fraction"),
    ("errors.map.range=0", "errors.map.range"),
    ("errors.map.offset_x=.nan", "errors.map.offset_x"),
])
def test_bad_values_name_the_key(override, needle):
    from locoplan.experiment.trial import validate_config

    with pytest.raises(ConfigError) as exc:
        validate_config(compose_config(["terrain=flat", override]))
    assert needle in exc.value.what


def test_unknown_model_is_an_error():
    with pytest.raises(ConfigError, match="noise_sd"):
        MapErrors.from_config({"noise_sd": 0.01})


@pytest.mark.slow
def test_a_short_trial_plans_on_the_noisy_map(tmp_path):
    """Closed loop, flat, 1 cm noise: rebuilt at every replan, the error the planner saw near the
    CoM is the noise's sigma, map_seen.png is written; errors none: no rebuild, no error."""
    from locoplan.experiment.trial import run_trial

    base = ["terrain=flat", "planner=nominal", "sim.max_time=3"]
    res = run_trial(compose_config([*base, "errors.map.noise_std=0.01"]), tmp_path)
    json.dumps({k: v for k, v in res.items() if not k.startswith("_")})
    assert res["replans"] >= 3 and res["map_rebuilds"] == res["replans"]
    assert res["map_error_rms_m"] == pytest.approx(0.01, rel=0.1)
    assert (tmp_path / "map_seen.png").is_file()
    off = tmp_path / "off"
    off.mkdir()
    res0 = run_trial(compose_config([*base, "sim.max_time=1.2"]), off)
    assert res0["map_rebuilds"] == 0 and res0["map_error_rms_m"] == 0.0
    assert not (off / "map_seen.png").exists()


def test_contact_normals_on_a_perceived_map_are_the_fitted_plane():
    """On a noisy perceived map the executor's contact normal is the plane fitted over
    controller.normal_window: a 10 deg slope with 1 cm noise reads within a few degrees; a two-cell
    gradient of the same map tilts far more. On the true map the normal is the terrain's own."""
    from locoplan.control.executor import PhaseExecutor
    from locoplan.planning.gait import gait_from_config
    from locoplan.robot.model import load_robot

    cfg = compose_config(["terrain=flat"])
    slope = math.tan(math.radians(10.0))
    truth = grid(lambda X, Y: slope * X)
    seen = perceived(truth, seed=2, noise_std=0.01)
    seen.observe(np.array([0.0, 0.0]))
    feet = {leg: np.array([0.3 * i, 0.0, 0.0]) for i, leg in enumerate(("lf", "rf", "lh", "rh"))}
    ex = PhaseExecutor(load_robot(cfg.robot), truth, gait_from_config(cfg.gait),
                       ControllerParams.from_config(cfg, cfg.sim.dt), feet)
    want = np.array([-slope, 0.0, 1.0]) / math.hypot(slope, 1.0)
    np.testing.assert_allclose(ex._normal(np.array([0.5, 0.1])), want, atol=1e-9)
    ex.set_map(seen.heightmap)
    fitted, raw = [], []
    for x in np.linspace(-0.5, 1.0, 16):
        fitted.append(math.degrees(math.acos(ex._normal(np.array([x, 0.13])) @ want)))
        raw.append(math.degrees(math.acos(seen.heightmap.normal(np.array(x), np.array(0.13))
                                          .reshape(3) @ want)))
    assert np.mean(fitted) < 6.0  # ~2.8 deg per axis expected: 0.01 m / sqrt(sum x^2)
    assert np.mean(raw) > 3 * np.mean(fitted)
    # beside a 10 cm drop (a stone's edge 3 cm away) the fit keeps to the foot's surface
    edge = grid(lambda X, Y: np.where(X < 0.03, 0.0, -0.10))
    ex.set_map(perceived(edge, seed=1).heightmap)
    np.testing.assert_allclose(ex._normal(np.array([0.0, 0.0])), [0.0, 0.0, 1.0], atol=1e-9)
