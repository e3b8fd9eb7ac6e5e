"""Image terrains: orientation (asymmetric image with a known bright corner), scaling, sidecars."""

import subprocess
import sys

import cv2
import numpy as np
import pytest
import yaml
from omegaconf import OmegaConf

from locoplan.errors import TerrainError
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


# ------------------------------------------------- peers' conventions: forward, origin, goal
TURNS = {"right": 0, "up": 1, "left": 2, "down": -1}
"""np.rot90 k that turns a forward=right picture into one whose +x points ``forward``."""


@pytest.mark.parametrize("forward", ["right", "up", "left", "down"])
def test_the_same_terrain_written_four_ways_gives_the_same_heightmap(tmp_path, forward):
    """A picture turned so +x points up / left / down, loaded with the matching ``forward``,
    is the same HeightMap as the forward=right picture, node for node."""
    img = asymmetric_image()
    img[30, 70] = 1234  # one odd pixel: any mirror or misplaced turn would move it
    cv2.imwrite(str(tmp_path / "right.png"), img)
    turned = np.ascontiguousarray(np.rot90(img, TURNS[forward]))
    cv2.imwrite(str(tmp_path / f"{forward}.png"), turned)
    ref = load(tmp_path / "right.png", z_min=-0.1, z_max=0.2)
    hm = load(tmp_path / f"{forward}.png", z_min=-0.1, z_max=0.2, forward=forward)
    assert hm.shape == ref.shape == (H, W)
    np.testing.assert_array_equal(hm.z, ref.z)
    assert hm.start == ref.start and hm.goal_x == ref.goal_x
    # and a known answer: the bright block is at the rear left (small x, large y)
    assert hm.height(0.05, (H - 1) * RES - 0.05) == pytest.approx(0.2)


def test_forward_up_means_the_image_top_is_ahead_and_its_left_is_plus_y(tmp_path):
    img = np.zeros((W, H), np.uint8)  # tall picture: walking up it
    img[:10, :10] = 255  # top-left pixels: far ahead (large x) and on the left (large y)
    cv2.imwrite(str(tmp_path / "up.png"), img)
    hm = load(tmp_path / "up.png", forward="up")
    assert hm.shape == (H, W)
    assert hm.height(hm.x_max - 0.05, hm.y_max - 0.05) == pytest.approx(0.255)
    assert hm.height(hm.x_max - 0.05, 0.05) == pytest.approx(0.0)
    assert hm.height(0.05, hm.y_max - 0.05) == pytest.approx(0.0)


def test_origin_center_puts_the_map_centre_at_zero_and_the_start_there(tmp_path):
    img = np.zeros((H, W), np.uint8)
    img[H // 2, W // 2] = 200  # the centre pixel
    cv2.imwrite(str(tmp_path / "c.png"), img)
    hm = load(tmp_path / "c.png", origin="center", goal_distance=0.8)
    assert (hm.x_min, hm.x_max) == pytest.approx((-(W - 1) * RES / 2, (W - 1) * RES / 2))
    assert (hm.y_min, hm.y_max) == pytest.approx((-(H - 1) * RES / 2, (H - 1) * RES / 2))
    assert hm.height(0.0, 0.0) == pytest.approx(0.2)
    assert hm.start == (0.0, 0.0) and hm.goal_x == pytest.approx(0.8)
    # a start in the centre frame, and the goal a distance ahead of it
    hm2 = load(tmp_path / "c.png", origin="center", start=[-0.3, 0.1], goal_distance=0.9)
    assert hm2.start == (-0.3, 0.1) and hm2.goal_x == pytest.approx(0.6)
    # corner: today's frame, the default start 0.6 m from the rear edge
    hm3 = load(tmp_path / "c.png", goal_distance=0.5)
    assert hm3.x_min == 0.0 and hm3.start == pytest.approx((0.6, 0.6))
    assert hm3.goal_x == pytest.approx(1.1)


def test_the_simulator_builds_the_centred_map_where_the_heightmap_says(tmp_path):
    """The MuJoCo hfield of an origin=center map: a ray cast down at (0, 0) and at a corner
    hits the heights the HeightMap gives there."""
    import mujoco

    from locoplan.terrain import add_terrain

    img = np.zeros((H, W), np.uint8)
    img[H // 2 - 2:H // 2 + 3, W // 2 - 2:W // 2 + 3] = 100  # block around the centre
    img[-5:, :5] = 250  # bottom-left pixels: the smallest x and y (forward: right)
    cv2.imwrite(str(tmp_path / "c.png"), img)
    hm = load(tmp_path / "c.png", origin="center")
    spec = mujoco.MjSpec()
    add_terrain(spec, hm)
    m = spec.compile()
    d = mujoco.MjData(m)
    mujoco.mj_forward(m, d)
    geomid = np.zeros(1, np.int32)
    for x, y in [(0.0, 0.0), (hm.x_min + 0.03, hm.y_min + 0.03), (0.5, 0.4)]:
        dist = mujoco.mj_ray(m, d, np.array([x, y, 2.0]), np.array([0, 0, -1.0]), None, 1, -1,
                             geomid)
        assert 2.0 - dist == pytest.approx(float(hm.height(x, y)), abs=1e-4)
    assert hm.height(0.0, 0.0) == pytest.approx(0.1) and hm.height(
        hm.x_min + 0.03, hm.y_min + 0.03) == pytest.approx(0.25)


@pytest.mark.parametrize("over, what, words", [
    ({"goal_x": 1.5, "goal_distance": 0.5}, "terrain.goal_distance", "not both"),
    ({"goal_distance": 1.5}, "terrain.goal_distance", "past its far edge"),
    ({"goal_distance": -0.2}, "terrain.goal_distance", "positive"),
    ({"goal_x": 5.0}, "terrain.goal_x", "on the map"),
    ({"forward": "north"}, "terrain.forward", "right, up, left, down"),
    ({"origin": "middle"}, "terrain.origin", "corner, center"),
    ({"hole_below": "deep"}, "terrain.hole_below", "none (no holes)"),
])
def test_bad_conventions_are_one_line_errors(tmp_path, over, what, words):
    from locoplan.errors import TerrainError

    cv2.imwrite(str(tmp_path / "f.png"), np.zeros((H, W), np.uint8))
    with pytest.raises(TerrainError) as err:
        load(tmp_path / "f.png", **over)
    assert str(err.value).startswith(what) and words in str(err.value)
    assert "\n" not in str(err.value)


@pytest.mark.parametrize("name", ["map.jpg", "map.png"])
def test_jpeg_is_refused_whatever_its_name(tmp_path, name):
    from locoplan.errors import TerrainError

    img = np.zeros((H, W), np.uint8)
    ok, buf = cv2.imencode(".jpg", img)
    assert ok
    (tmp_path / name).write_bytes(buf.tobytes())
    with pytest.raises(TerrainError, match="not a JPEG: its lossy compression"):
        load(tmp_path / name)


# ------------------------------------------------------------ hole threshold from the map
def test_derived_hole_threshold_on_the_shipped_examples(tmp_path):
    """stones16 without its sidecar's hole_below gets holes exactly on its pit floor; steps8 and
    rough16 (hole_below null) get none."""
    hm = load("stones16.png", {"hole_below"}, hole_below=None)
    stones_min = hm.z[hm.z > 0.01].min()  # lowest stone top, 0.14-0.18 m
    assert 0.0 < hm.hole_below < stones_min
    assert hm.hole_below == pytest.approx(stones_min / 2)  # middle of the empty band
    np.testing.assert_array_equal(hm.z < hm.hole_below, hm.z < 0.01)  # the pit floor, only
    assert load("steps8.png").hole_below is None
    assert load("rough16.png").hole_below is None
    assert load("stones16.png").hole_below == 0.05  # a given threshold is kept
    assert load("stones16.png", {"hole_below"}, hole_below="none").hole_below is None


@pytest.mark.slow
@pytest.mark.parametrize("overrides, holes", [
    (["terrain=gap"], True), (["terrain=gap", "terrain.far_side=-0.12"], True),
    (["terrain=stepping_stones"], True), (["terrain=paper_stones"], True),
    (["terrain=flat"], False), (["terrain=stairs"], False),
    (["terrain=stairs", "terrain.direction=down"], False),
    (["terrain=stairs", "terrain.direction=up_down"], False), (["terrain=pallet"], False),
    (["terrain=ramp"], False), (["terrain=ramp", "terrain.direction=down"], False),
])
def test_derived_hole_threshold_on_generated_terrains(overrides, holes):
    """The rule on the generators' maps: holes exactly where the generator put its own (the gap
    or pit floor), none on stairs, ramps and pallets (even 42 cm down stairs)."""
    from dataclasses import replace

    from locoplan.config import compose_config
    from locoplan.terrain.image import derive_hole_below

    cfg = compose_config(overrides)
    hm = build_heightmap(cfg.terrain, np.random.default_rng(0), set(cfg.terrain.keys()))
    derived = derive_hole_below(replace(hm, hole_below=None), 0.12)
    if not holes:
        assert derived is None
        return
    np.testing.assert_array_equal(hm.z < derived, hm.z < hm.hole_below)
    assert (hm.z < derived).any()


def test_a_sidecar_that_is_not_utf8_is_one_line(tmp_path):
    from locoplan.errors import TerrainError
    from locoplan.terrain.image import read_sidecar

    png = tmp_path / "m.png"
    png.write_bytes(b"")
    (tmp_path / "m.yaml").write_bytes(b"resolution: 0.02\nname: \xff\xfe\n")
    with pytest.raises(TerrainError, match="expected UTF-8 YAML text"):
        read_sidecar(png)


def _must_not_decode(*args, **kwargs):
    raise AssertionError("the file was decoded")


@pytest.mark.parametrize("suffix", [".png", ".npy", ".tif"])
def test_a_file_above_max_pixels_is_refused_from_its_header_before_decoding(tmp_path,
                                                                            monkeypatch, suffix):
    """A 2001 x 2000 file (4 002 000 pixels) is over the shipped 4 000 000 limit; the size is
    read from the header (PNG IHDR, .npy header, TIFF via Pillow), nothing is decoded."""
    path = tmp_path / f"big{suffix}"
    big = np.zeros((2000, 2001), np.uint8)
    np.save(path, big) if suffix == ".npy" else cv2.imwrite(str(path), big)
    monkeypatch.setattr(cv2, "imread", _must_not_decode)
    with pytest.raises(TerrainError) as exc:
        load(path)
    assert exc.value.what == f"terrain.path '{path}'"
    assert "expected at most 4000000 pixels (terrain.max_pixels), got 2001 x 2000 = 4002000" \
        in exc.value.message


def test_max_pixels_is_a_config_value_and_the_limit_is_inclusive(tmp_path):
    path = tmp_path / "corner.png"
    cv2.imwrite(str(path), asymmetric_image())
    assert load(path, max_pixels=H * W).z.shape == (H, W)
    with pytest.raises(TerrainError, match=f"at most {H * W - 1} pixels"):
        load(path, max_pixels=H * W - 1)
    with pytest.raises(TerrainError, match=r"terrain\.max_pixels"):
        load(path, max_pixels=0)


@pytest.mark.slow
def test_a_huge_image_is_one_line_exit_2_nothing_written(tmp_path):
    path = tmp_path / "huge.png"  # 10000 x 10000 pixels in about 130 kB
    cv2.imwrite(str(path), np.zeros((10000, 10000), np.uint8))
    out = tmp_path / "run"
    r = subprocess.run([sys.executable, "-m", "locoplan.cli", "plan", "terrain=image",
                        f"terrain.path={path}", "--out", str(out)], cwd=tmp_path,
                       capture_output=True, text=True, timeout=600, check=False)
    assert r.returncode == 2, r.stderr
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith(f"error: terrain.path '{path}': expected at "
                                                   "most 4000000 pixels")
    assert not out.exists()
