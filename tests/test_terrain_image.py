"""Image terrains: orientation (asymmetric image with a known bright corner), scaling, sidecars."""

import cv2
import numpy as np
import pytest
import yaml
from omegaconf import OmegaConf

from locoplan.paths import configs_dir, terrains_dir
from locoplan.terrain import CostMap, build_heightmap

RES = 0.02
H, W = 61, 101  # 1.2 x 2.0 m


def image_cfg(path, **over):
    base = OmegaConf.load(configs_dir() / "terrain" / "image.yaml")
    return OmegaConf.merge(base, {"path": str(path), **over})


def load(path, explicit=None, **over):
    return build_heightmap(image_cfg(path, **over), np.random.default_rng(0), explicit)


def asymmetric_image(dtype=np.uint16):
    """Dark ground, a bright 10 x 10 px block in the TOP-LEFT corner, a mid-grey block in the
    BOTTOM-RIGHT corner."""
    top = np.iinfo(dtype).max
    img = np.zeros((H, W), dtype)
    img[:10, :10] = top
    img[-10:, -10:] = top // 2
    return img


def test_orientation_top_row_is_largest_y_columns_along_x(tmp_path):
    path = tmp_path / "corner.png"
    cv2.imwrite(str(path), asymmetric_image())
    hm = load(path, z_min=-0.1, z_max=0.2)
    x_max, y_max = (W - 1) * RES, (H - 1) * RES
    assert (hm.x_min, hm.y_min, hm.x_max, hm.y_max) == pytest.approx((0, 0, x_max, y_max))
    # top-left of the picture: small x, large y
    assert hm.height(0.05, y_max - 0.05) == pytest.approx(0.2)
    # bottom-right of the picture: large x, small y; 32767 / 65535 of the range
    assert hm.height(x_max - 0.05, 0.05) == pytest.approx(-0.1 + 0.3 * 32767 / 65535)
    for x, y in [(0.05, 0.05), (x_max - 0.05, y_max - 0.05), (1.0, 0.6)]:
        assert hm.height(x, y) == pytest.approx(-0.1)
    # pixel (row r, column c) sits at x = c * res, y = (H - 1 - r) * res
    assert hm.height(9 * RES, (H - 1 - 9) * RES) == pytest.approx(0.2)
    assert hm.height(10 * RES, (H - 1 - 9) * RES) == pytest.approx(-0.1)
    assert hm.height(9 * RES, (H - 1 - 10) * RES) == pytest.approx(-0.1)


@pytest.mark.parametrize("channels", [3, 4])
def test_equal_channel_rgb_and_rgba_read_as_their_grey(tmp_path, channels):
    """Elevation maps saved as RGB(A) with three equal channels load as the grey image does."""
    grey = asymmetric_image(np.uint8)
    cv2.imwrite(str(tmp_path / "grey.png"), grey)
    col = np.repeat(grey[:, :, None], channels, axis=2)
    if channels == 4:
        col[:, :, 3] = 255  # opaque alpha, ignored
    cv2.imwrite(str(tmp_path / "colour.png"), col)
    a = load(tmp_path / "grey.png", z_min=-0.1, z_max=0.2)
    b = load(tmp_path / "colour.png", z_min=-0.1, z_max=0.2)
    np.testing.assert_array_equal(a.z, b.z)
    assert b.height(0.05, (H - 1) * RES - 0.05) == pytest.approx(0.2)


def test_eight_bit_scaling_and_default_start_goal(tmp_path):
    img = np.tile((np.arange(W) * 255 // (W - 1)).astype(np.uint8), (H, 1))  # rises along x
    path = tmp_path / "ramp8.png"
    cv2.imwrite(str(path), img)
    hm = load(path, z_min=0.0, z_max=0.255)
    c = np.array([0, 50, 100])
    np.testing.assert_allclose(hm.height(c * RES, np.full(3, 0.3)), img[0, c] / 255 * 0.255)
    assert hm.start == pytest.approx((0.6, 0.6)) and hm.goal_x == pytest.approx(1.4)


def test_npy_in_metres_same_orientation(tmp_path):
    z = np.zeros((H, W))
    z[:10, :10] = 0.07  # first rows = top = largest y
    path = tmp_path / "corner.npy"
    np.save(path, z)
    hm = load(path, z_min=5.0, z_max=9.0)  # unused for .npy
    assert hm.height(0.05, (H - 1) * RES - 0.05) == pytest.approx(0.07)
    assert hm.height(0.05, 0.05) == pytest.approx(0.0)


def test_sidecar_beats_defaults_and_overrides_beat_sidecar(tmp_path):
    path = tmp_path / "field.png"
    cv2.imwrite(str(path), np.zeros((H, W), np.uint8))
    side = {"resolution": 0.025, "start": [0.7, 0.5], "goal_x": 1.9, "z_min": 0.3,
            "z_max": 0.5, "hole_below": -1.0}
    (tmp_path / "field.yaml").write_text(yaml.safe_dump(side))
    hm = load(path)
    assert hm.resolution == 0.025 and hm.start == (0.7, 0.5) and hm.goal_x == 1.9
    assert hm.height(1.0, 0.5) == pytest.approx(0.3) and hm.hole_below == -1.0
    hm2 = load(path, {"terrain.resolution", "goal_x"}, resolution=0.03, goal_x=2.5)
    assert hm2.resolution == 0.03 and hm2.goal_x == 2.5 and hm2.start == (0.7, 0.5)


def test_relative_path_finds_bundled_examples():
    names = sorted(p.name for p in terrains_dir().glob("*.png"))
    assert len(names) >= 3
    costmap_cfg = OmegaConf.load(configs_dir() / "config.yaml").costmap
    for name in names:
        hm = load(name)
        assert hm.name == f"image:{name}"
        CostMap(hm, costmap_cfg)
