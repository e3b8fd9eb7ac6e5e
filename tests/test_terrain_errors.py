"""Bad terrain input: one-line TerrainErrors naming the input and what was expected."""

import cv2
import numpy as np
import pytest
import yaml
from omegaconf import OmegaConf

from locoplan.errors import LocoplanError, TerrainError
from locoplan.paths import configs_dir
from locoplan.terrain import build_heightmap

RES = 0.02


def cfg(name, **over):
    base = OmegaConf.load(configs_dir() / "terrain" / f"{name}.yaml")
    return OmegaConf.merge(base, over)


def fails(terrain_cfg, what_part, msg_part):
    with pytest.raises(TerrainError) as info:
        build_heightmap(terrain_cfg, np.random.default_rng(0))
    err = info.value
    assert isinstance(err, LocoplanError) and err.exit_code == 2
    assert what_part in err.what, err
    assert msg_part in err.message, err
    assert "\n" not in str(err)
    return err


def save_npy(tmp_path, z, name="map.npy"):
    path = tmp_path / name
    np.save(path, z)
    return path


def test_missing_file(tmp_path):
    path = tmp_path / "nope.png"
    fails(cfg("image", path=str(path)), f"terrain.path '{path}'", "expected an existing file")


def test_no_path():
    fails(cfg("image"), "terrain.path", "expected the path")


def test_not_an_image(tmp_path):
    path = tmp_path / "notes.png"
    path.write_text("hello")
    fails(cfg("image", path=str(path)), "notes.png", "expected a readable grayscale image")


def test_colour_image_with_unequal_channels(tmp_path):
    path = tmp_path / "rgb.png"
    img = np.zeros((60, 100, 3), np.uint8)
    img[10, 10, 2] = 7  # one red pixel: not a grey map
    cv2.imwrite(str(path), img)
    fails(cfg("image", path=str(path)), "rgb.png", "colour channels differ")



def test_three_d_array(tmp_path):
    path = save_npy(tmp_path, np.zeros((60, 100, 2)))
    fails(cfg("image", path=str(path)), "map.npy", "2-D array")


def test_not_a_npy(tmp_path):
    path = tmp_path / "bad.npy"
    path.write_text("not numpy")
    fails(cfg("image", path=str(path)), "bad.npy", "expected a NumPy .npy")


@pytest.mark.parametrize("bad", [np.nan, np.inf, -np.inf])
def test_non_finite_heights(tmp_path, bad):
    z = np.zeros((60, 100))
    z[5, 7] = bad
    fails(cfg("image", path=str(save_npy(tmp_path, z))), "map.npy", "row 5, column 7")


def test_map_smaller_than_the_robot(tmp_path):
    path = save_npy(tmp_path, np.zeros((30, 100)))  # 2.0 x 0.58 m
    fails(cfg("image", path=str(path)), "map.npy", "at least 1.2 x 0.8 m")


@pytest.mark.parametrize("res", [0.0, -0.02])
def test_bad_resolution(tmp_path, res):
    path = save_npy(tmp_path, np.zeros((60, 100)))
    fails(cfg("image", path=str(path), resolution=res), "terrain.resolution", "positive")
    fails(cfg("flat", resolution=res), "terrain.resolution", "positive")


def test_z_max_not_above_z_min(tmp_path):
    path = tmp_path / "g.png"
    cv2.imwrite(str(path), np.zeros((60, 100), np.uint16))
    fails(cfg("image", path=str(path), z_min=0.2, z_max=0.2), "terrain.z_max", "z_max > z_min")


@pytest.mark.parametrize("start", [[-0.5, 0.6], [0.6, 5.0], [0.1, 0.6]])
def test_start_outside_the_map(tmp_path, start):
    path = save_npy(tmp_path, np.zeros((60, 100)))
    fails(cfg("image", path=str(path), start=start), "terrain.start", "on the map")


def test_start_in_a_hole(tmp_path):
    z = np.zeros((60, 100))
    z[25:35, 25:35] = -1.0  # around x = 0.6, y = 0.6 (rows flip, symmetric here)
    path = save_npy(tmp_path, z)
    fails(cfg("image", path=str(path), start=[0.6, 0.6], hole_below=-0.5), "terrain.start",
          "expected solid ground at the start")


def test_a_nominal_foot_in_a_hole(tmp_path):
    z = np.zeros((60, 100))
    ix, iy = round((0.6 + 0.37) / RES), round((0.6 - 0.32) / RES)
    z[59 - iy - 2:59 - iy + 3, ix - 2:ix + 3] = -1.0  # under the right front foot
    path = save_npy(tmp_path, z)
    fails(cfg("image", path=str(path), start=[0.6, 0.6], hole_below=-0.5), "terrain.start",
          "nominal feet")


def test_start_too_uneven_to_stand(tmp_path):
    z = np.zeros((60, 100))
    z[:, 40:] = 0.3  # a 30 cm step between hind and front feet
    path = save_npy(tmp_path, z)
    fails(cfg("image", path=str(path), start=[0.6, 0.6]), "terrain.start", "flat enough")


def test_stepping_stone_start_off_the_pallet():
    fails(cfg("stepping_stones", start=[1.2, 0.0]), "terrain.start", "hole_below")


def test_unknown_generator():
    fails(OmegaConf.create({"name": "lava"}), "terrain.name 'lava'", "expected one of")


@pytest.mark.parametrize("override,what", [
    ({"resolution": "fine"}, "terrain.resolution"),
    ({"start": [1.0]}, "terrain.start"),
    ({"start": "origin"}, "terrain.start"),
    ({"goal_x": -5.0}, "terrain.goal_x"),
    ({"count": 0}, "terrain.count"),
    ({"direction": "sideways"}, "terrain.direction"),
])
def test_malformed_values(override, what):
    fails(cfg("stairs", **override), what, "expected")


def test_gap_hole_threshold_must_separate_floor_and_sides():
    fails(cfg("gap", far_side=-0.3), "terrain.hole_below", "between the gap floor")


def test_sidecar_unknown_key_and_bad_yaml(tmp_path):
    path = save_npy(tmp_path, np.zeros((60, 100)))
    side = tmp_path / "map.yaml"
    side.write_text(yaml.safe_dump({"resolutoin": 0.02}))
    fails(cfg("image", path=str(path)), "map.yaml", "unknown key(s) resolutoin")
    side.write_text("resolution: [0.02\n")
    fails(cfg("image", path=str(path)), "map.yaml", "expected readable YAML")
    side.write_text("resolution: fine\n")
    fails(cfg("image", path=str(path)), "terrain.resolution", "expected a positive number")
