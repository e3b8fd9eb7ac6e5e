"""The authors' stepping-stone field (paper.md section 10) against numbers worked out by hand.

World frame: every listed x + 0.12 (the terrain server's x-offset), every listed top - 0.14, so
platforms at 0, stone tops at -0.08, floor at -0.24.
"""

import numpy as np
import pytest
from omegaconf import OmegaConf

from locoplan.config import compose_config
from locoplan.paths import configs_dir
from locoplan.terrain import build_heightmap

# paper.md section 10, listed (x, y, yaw); world x = x + 0.12
LISTED_STONES = [(0.85, 0.28, 0.44), (0.815, -0.25, -0.44), (1.17, 0.16, 0.35),
                 (1.13, -0.24, -0.21), (1.39, 0.43, 0.73), (1.46, 0.10, 0.0), (1.40, -0.30, -0.1)]


def field(trial_seed=0, **over):
    base = OmegaConf.load(configs_dir() / "terrain" / "paper_stones.yaml")
    return build_heightmap(OmegaConf.merge(base, over), np.random.default_rng(trial_seed))


def test_paper_stones_is_the_default_scenario():
    cfg = compose_config([])
    assert cfg.terrain.name == "paper_stones"
    hm = build_heightmap(cfg.terrain, np.random.default_rng(0))
    assert hm.start == (0.12, 0.0) and hm.goal_x == pytest.approx(2.33)
    assert hm.hole_below == -0.16


def test_paper_stones_levels_platforms_stones_floor():
    hm = field()
    np.testing.assert_array_equal(np.unique(hm.z), [-0.24, -0.08, 0.0])
    # stone centres: 8 cm below the platforms
    x = np.array([s[0] + 0.12 for s in LISTED_STONES])
    y = np.array([s[1] for s in LISTED_STONES])
    np.testing.assert_allclose(hm.height(x, y), -0.08, atol=1e-12)
    assert not hm.is_hole(x, y).any()
    # start platform (x -0.48..0.72, y +-0.4) and end platform (x 1.73..2.93, y +-0.6) at 0
    px = np.array([-0.45, 0.12, 0.70, 1.75, 2.13, 2.53, 2.90, 1.75, 2.90])
    py = np.array([0.38, 0.0, -0.38, 0.0, 0.58, -0.58, 0.0, 0.58, -0.58])
    np.testing.assert_allclose(hm.height(px, py), 0.0, atol=1e-12)
    # floor between the stones and around the platforms (each point > 18 cm from every stone
    # centre: half a 22 cm stone's diagonal 15.6 cm plus a 2 cm cell)
    fx = np.array([0.755, 1.12, 1.42, 1.33, 1.71, 1.0, 1.1, -0.55, 0.12, 2.98, 2.13])
    fy = np.array([0.0, 0.0, -0.08, -0.06, -0.05, 0.55, -0.55, 0.0, 0.45, 0.0, 0.65])
    np.testing.assert_allclose(hm.height(fx, fy), -0.24, atol=1e-12)
    assert hm.is_hole(fx, fy).all()


@pytest.mark.parametrize("inside, outside", [
    # stone (1.39, 0.43, 0.73): world centre (1.51, 0.43), cos 0.73 = 0.7452, sin 0.73 = 0.6669;
    # corner (+0.11, +0.11) in the stone's frame -> (1.51 + 0.11 (c - s), 0.43 + 0.11 (s + c))
    # = (1.5186, 0.5853); 1 cm inside (0.10, 0.10) and outside (0.12, 0.12) of both edges:
    ((1.5178, 0.5712), (1.5194, 0.5994)),
    # stone (0.815, -0.25, -0.44): world (0.935, -0.25), c = 0.9048, s = -0.4259; corner
    # (+0.11, -0.11) -> (0.935 + 0.11 (c + s), -0.25 + 0.11 (s - c)) = (0.9877, -0.3964)
    ((0.9829, -0.3831), (0.9925, -0.4097)),
    # stone (1.17, 0.16, 0.35): world (1.29, 0.16), c = 0.9394, s = 0.3429; corner
    # (-0.11, +0.11) -> (1.29 - 0.11 (c + s), 0.16 + 0.11 (c - s)) = (1.1490, 0.2256)
    ((1.1618, 0.2196), (1.1361, 0.2316)),
])
def test_paper_stones_yawed_corner_one_cm_in_and_out(inside, outside):
    hm = field(resolution=0.002)  # 2 mm cells: the 1 cm margins are not blurred by the bilinear
    assert hm.height(*inside) == pytest.approx(-0.08, abs=1e-12)
    assert hm.height(*outside) == pytest.approx(-0.24, abs=1e-12)


def test_paper_stones_end_platform_holds_all_feet_at_the_goal():
    hm = field()
    # the nominal feet at (+-0.37, +-0.32) from the CoM, and each of them half a 0.36 m crawl
    # stride (0.18 m) further forward or back, with the CoM at the goal
    for dx in (-0.55, -0.37, 0.37, 0.55):
        x = np.full(2, hm.goal_x + dx)
        y = np.array([0.32, -0.32])
        np.testing.assert_allclose(hm.height(x, y), 0.0, atol=1e-12)
        assert not hm.is_hole(x, y).any()
    assert hm.x_max >= hm.goal_x + 1.0


def test_paper_stones_same_field_for_every_trial_seed_without_jitter():
    a, b = field(trial_seed=1), field(trial_seed=2)
    assert np.array_equal(a.z, b.z)
    rng = np.random.default_rng(5)
    before = rng.bit_generator.state
    build_heightmap(OmegaConf.load(configs_dir() / "terrain" / "paper_stones.yaml"), rng)
    assert rng.bit_generator.state == before, "no draws from the trial rng at zero jitter"
    # with jitter the trial seed moves the stones, and terrain.seed fixes them across trials
    j1, j2 = field(trial_seed=1, pos_jitter=0.03), field(trial_seed=2, pos_jitter=0.03)
    assert not np.array_equal(j1.z, j2.z) and not np.array_equal(j1.z, a.z)
    f1 = field(trial_seed=1, yaw_jitter=0.2, seed=7)
    f2 = field(trial_seed=2, yaw_jitter=0.2, seed=7)
    assert np.array_equal(f1.z, f2.z) and not np.array_equal(f1.z, a.z)


def test_paper_stones_rejects_hole_below_outside_floor_and_stones():
    from locoplan.errors import TerrainError

    for hole in (-0.30, -0.05):
        with pytest.raises(TerrainError, match="hole_below"):
            field(hole_below=hole)
