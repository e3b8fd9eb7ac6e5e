"""Generators against their geometry: known heights at known x, the paper's stone field."""

import cv2
import numpy as np
import pytest
from omegaconf import OmegaConf

from locoplan.config import compose_config
from locoplan.paths import configs_dir
from locoplan.terrain import GENERATORS, build_heightmap
from locoplan.terrain.validate import NOMINAL_FEET


def cfg(name, **over):
    base = OmegaConf.load(configs_dir() / "terrain" / f"{name}.yaml")
    return OmegaConf.merge(base, over)


def build(name, seed=0, **over):
    return build_heightmap(cfg(name, **over), np.random.default_rng(seed))


@pytest.mark.parametrize("name", sorted(GENERATORS))
def test_every_generator_config_composes_and_builds(name):
    hm = build_heightmap(compose_config([f"terrain={name}"]).terrain, np.random.default_rng(0))
    sx, sy = hm.start
    assert hm.x_min <= sx - 1.0 + 1e-9 and hm.x_max >= hm.goal_x + 1.0 - 1e-9
    feet = np.array(NOMINAL_FEET) + [sx, sy]
    z_feet = hm.height(feet[:, 0], feet[:, 1])
    assert np.ptp(z_feet) < 1e-9, "the start area is flat"
    assert not hm.is_hole(feet[:, 0], feet[:, 1]).any()


def test_flat():
    hm = build("flat")
    assert hm.goal_x == 3.0 and np.all(hm.z == 0.0) and hm.hole_below is None


def test_stairs_up_heights_at_known_x():
    hm = build("stairs", first_step=1.0, rise=0.14, tread=0.48, count=3)
    x = np.array([0.5, 1.24, 1.72, 2.20, 3.0])
    np.testing.assert_allclose(hm.height(x, 0 * x), [0.0, 0.14, 0.28, 0.42, 0.42], atol=1e-12)


def test_stairs_up_down_and_down():
    hm = build("stairs", first_step=1.0, count=2, direction="up_down", landing=1.0)
    # risers up at 1.0, 1.48; down at 2.48, 2.96
    x = np.array([0.5, 1.2, 2.0, 2.7, 3.5])
    np.testing.assert_allclose(hm.height(x, 0 * x), [0, 0.14, 0.28, 0.14, 0], atol=1e-12)
    down = build("stairs", first_step=1.0, count=2, direction="down")
    assert down.height(2.0, 0.0) == pytest.approx(-0.28)


def test_pallet_two_steps_of_ten_cm():
    hm = build("pallet")
    x = np.array([0.5, 1.0, 1.5])  # first step at 0.8, 0.4 m deep
    np.testing.assert_allclose(hm.height(x, 0 * x), [0.0, 0.1, 0.2], atol=1e-12)


def test_step_up_down_block_and_one_way():
    hm = build("step", step_x=1.0, height=0.3, length=1.2)
    x = np.array([0.5, 1.1, 2.1, 2.3, 3.0])  # block on [1.0, 2.2)
    np.testing.assert_allclose(hm.height(x, 0 * x), [0, 0.3, 0.3, 0, 0], atol=1e-12)
    assert hm.goal_x == pytest.approx(3.0)
    up = build("step", step_x=1.0, height=0.3, direction="up")
    assert up.height(2.5, 0.0) == pytest.approx(0.3) and up.goal_x == pytest.approx(1.8)
    down = build("step", step_x=1.0, height=0.3, direction="down")
    assert down.height(2.5, 0.0) == pytest.approx(-0.3)


def test_hurdle_bar_at_known_x():
    hm = build("hurdle", hurdle_x=1.0, height=0.25, thickness=0.06)
    x = np.array([0.9, 1.0, 1.04, 1.2])  # bar on [1.0, 1.06)
    np.testing.assert_allclose(hm.height(x, 0 * x), [0, 0.25, 0.25, 0], atol=1e-12)
    assert hm.goal_x == pytest.approx(1.86) and hm.hole_below is None


def test_hurdle_thinner_than_a_cell_is_refused():
    from locoplan.errors import TerrainError

    with pytest.raises(TerrainError, match=r"terrain\.thickness 0\.01: expected a bar"):
        build("hurdle", thickness=0.01)


def test_ramp_angle_and_normal():
    angle = np.deg2rad(10.0)
    hm = build("ramp", angle=float(angle), ramp_x=1.0, length=2.0)
    x = np.array([1.5, 2.0, 2.5])
    np.testing.assert_allclose(hm.height(x, 0 * x), np.tan(angle) * (x - 1.0), atol=1e-12)
    tilt = np.arccos(hm.normal(x, 0 * x)[:, 2])
    np.testing.assert_allclose(tilt, angle, atol=1e-9)
    assert hm.goal_x == pytest.approx(3.8)


@pytest.mark.parametrize("far", [0.0, 0.06, -0.12])
def test_gap_width_depth_far_side(far):
    hm = build("gap", gap_x=1.0, gap_width=0.26, depth=0.5, far_side=far)
    x = np.array([0.9, 1.05, 1.2, 1.4])
    np.testing.assert_allclose(hm.height(x, 0 * x), [0, -0.5, -0.5, far], atol=1e-12)
    assert hm.is_hole(x, 0 * x).tolist() == [False, True, True, False]


def stone_field(seed=0, **over):
    return build("stepping_stones", seed=seed, **over)


def test_stepping_stones_levels_follow_the_paper():
    hm = stone_field(height_jitter=0.0)
    assert hm.height(0.0, 0.0) == pytest.approx(0.24)  # start pallet top
    assert hm.height(hm.goal_x, 0.0) == pytest.approx(0.24)  # end pallet top
    field = hm.z[:, (hm.xs() > 0.62) & (hm.xs() < 1.78)]
    levels = np.unique(field)
    np.testing.assert_allclose(levels, [0.0, 0.16], atol=1e-12)  # floor, stones 8 cm below
    assert hm.hole_below == 0.05 and hm.is_hole(1.2, 0.0)


def test_stepping_stones_count_size_and_jitter_bounds():
    hm = stone_field(seed=3)
    cols = (hm.xs() > 0.62) & (hm.xs() < 1.78)
    stones = (hm.z[:, cols] > 0.1).astype(np.uint8)
    n, _labels, stats, _ = cv2.connectedComponentsWithStats(stones, connectivity=4)
    areas = stats[1:, cv2.CC_STAT_AREA] * hm.resolution**2
    assert n - 1 == 6  # 3 stones per lane, 2 lanes
    np.testing.assert_allclose(areas, 0.22**2, rtol=0.25)
    tops = hm.z[:, cols][stones > 0]
    assert tops.min() >= 0.14 - 1e-12 and tops.max() <= 0.18 + 1e-12


def test_stepping_stones_are_reproducible_and_seedable():
    a, b, c = stone_field(seed=1), stone_field(seed=1), stone_field(seed=2)
    assert np.array_equal(a.z, b.z) and not np.array_equal(a.z, c.z)
    fixed = cfg("stepping_stones", seed=7)
    d = build_heightmap(fixed, np.random.default_rng(1))
    e = build_heightmap(fixed, np.random.default_rng(99))
    assert np.array_equal(d.z, e.z), "terrain.seed fixes the field across trial seeds"
    assert not np.array_equal(d.z, a.z)


def test_stepping_stones_without_jitter_at_known_positions():
    hm = stone_field(pos_jitter=0.0, yaw_jitter=0.0, height_jitter=0.0)
    # field 0.6..1.8, 3 stones of 0.22: equal gaps (1.2 - 0.66) / 4 = 0.135
    centres = 0.6 + 0.135 + 0.11 + np.arange(3) * 0.355
    for y in (0.32, -0.32):
        np.testing.assert_allclose(hm.height(centres, np.full(3, y)), 0.16)
        np.testing.assert_allclose(hm.height(centres, np.full(3, y + 0.14)), 0.0)
        np.testing.assert_allclose(hm.height(centres - 0.16, np.full(3, y)), 0.0)
