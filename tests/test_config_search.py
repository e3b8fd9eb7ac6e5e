"""Where configs and terrain files are found: $LOCOPLAN_CONFIG_DIR, ./configs, the shipped ones
(first match wins); relative terrain paths in the working directory, ./terrains, shipped."""

import subprocess
import sys

import cv2
import numpy as np
import pytest

from locoplan.config import compose_config
from locoplan.errors import ConfigError, TerrainError
from locoplan.paths import CONFIG_DIR_ENV, configs_dir, terrains_dir


def _my_gap(folder, width):
    """A user's terrain option: the shipped gap with another width."""
    text = (configs_dir() / "terrain" / "gap.yaml").read_text()
    lines = [f"gap_width: {width}" if ln.startswith("gap_width:") else ln
             for ln in text.splitlines()]
    path = folder / "terrain" / "mygap.yaml"
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text("\n".join(lines) + "\n")
    return path


def test_a_configs_folder_in_the_working_directory_is_searched(tmp_path, monkeypatch):
    monkeypatch.delenv(CONFIG_DIR_ENV, raising=False)
    _my_gap(tmp_path / "configs", 0.123)
    monkeypatch.chdir(tmp_path)
    cfg = compose_config(["terrain=mygap"])
    assert cfg.terrain.gap_width == 0.123
    assert cfg.planner.name == "coupled"  # everything else still from the shipped configs


def test_another_tools_configs_folder_is_not_taken_for_ours(tmp_path, monkeypatch):
    monkeypatch.delenv(CONFIG_DIR_ENV, raising=False)
    (tmp_path / "configs").mkdir()
    (tmp_path / "configs" / "config.yaml").write_text("model: resnet50\n")  # not locoplan's
    monkeypatch.chdir(tmp_path)
    cfg = compose_config([])
    assert cfg.planner.name == "coupled" and "model" not in cfg


def test_the_working_directory_beats_the_shipped_configs(tmp_path, monkeypatch):
    monkeypatch.delenv(CONFIG_DIR_ENV, raising=False)
    mine = _my_gap(tmp_path / "configs", 0.321)
    mine.rename(mine.with_name("gap.yaml"))  # same name as a shipped option
    monkeypatch.chdir(tmp_path)
    assert compose_config(["terrain=gap"]).terrain.gap_width == 0.321


def test_the_environment_variable_comes_first(tmp_path, monkeypatch):
    _my_gap(tmp_path / "configs", 0.11)
    _my_gap(tmp_path / "elsewhere", 0.22)
    monkeypatch.chdir(tmp_path)
    monkeypatch.setenv(CONFIG_DIR_ENV, str(tmp_path / "elsewhere"))
    assert compose_config(["terrain=mygap"]).terrain.gap_width == 0.22


def test_an_environment_variable_naming_no_folder_is_an_error(tmp_path, monkeypatch):
    monkeypatch.setenv(CONFIG_DIR_ENV, str(tmp_path / "nowhere"))
    with pytest.raises(ConfigError, match=CONFIG_DIR_ENV):
        compose_config([])


def test_an_unknown_option_says_where_it_was_looked_for(tmp_path, monkeypatch):
    monkeypatch.delenv(CONFIG_DIR_ENV, raising=False)
    monkeypatch.chdir(tmp_path)
    with pytest.raises(ConfigError, match="terrain=mygap") as e:
        compose_config(["terrain=mygap"])
    assert str(configs_dir().resolve()) in str(e.value)


@pytest.mark.slow
def test_plan_finds_a_users_terrain_option_from_the_command_line(tmp_path):
    # the bad value proves the option was found: it is checked, not "Could not find"
    _my_gap(tmp_path / "configs", -0.5)
    r = subprocess.run([sys.executable, "-m", "locoplan.cli", "plan", "terrain=mygap",
                        "--out", str(tmp_path / "run")], cwd=tmp_path, capture_output=True,
                       text=True, timeout=300, check=False)
    assert r.returncode == 2
    assert r.stderr.strip() == "error: terrain.gap_width: expected a positive number, got -0.5"


def _png(path):
    path.parent.mkdir(parents=True, exist_ok=True)
    cv2.imwrite(str(path), np.full((61, 101), 40, np.uint8))
    return path


@pytest.mark.slow
def test_relative_terrain_paths_are_tried_in_cwd_then_terrains_then_shipped(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    _png(tmp_path / "terrains" / "mine.png")
    cfg = compose_config(["terrain=image", "terrain.path=mine.png"])
    assert cfg.terrain.path == str((tmp_path / "terrains" / "mine.png").resolve())
    _png(tmp_path / "mine.png")  # the working directory wins over ./terrains
    cfg = compose_config(["terrain=image", "terrain.path=mine.png"])
    assert cfg.terrain.path == str((tmp_path / "mine.png").resolve())
    cfg = compose_config(["terrain=image", "terrain.path=steps8.png"])  # a shipped example
    assert cfg.terrain.path == str((terrains_dir() / "steps8.png").resolve())


def test_a_missing_terrain_file_lists_the_places_tried(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    with pytest.raises(TerrainError) as e:
        compose_config(["terrain=image", "terrain.path=nothere.png"])
    msg = str(e.value)
    for d in (tmp_path, tmp_path / "terrains", terrains_dir().resolve()):
        assert str(d / "nothere.png") in msg


def test_a_config_file_edited_between_two_compositions_is_read_again(tmp_path, monkeypatch):
    """compose_config keeps each group composition for the process (the tests compose hundreds
    of configs); an edit of a config file, even one that keeps its size, is composed anew."""
    monkeypatch.delenv(CONFIG_DIR_ENV, raising=False)
    monkeypatch.chdir(tmp_path)
    _my_gap(tmp_path / "configs", 0.123)
    assert compose_config(["terrain=mygap"]).terrain.gap_width == 0.123
    assert compose_config(["terrain=mygap", "seed=1"]).terrain.gap_width == 0.123
    _my_gap(tmp_path / "configs", 0.321)  # the same size, at once
    assert compose_config(["terrain=mygap"]).terrain.gap_width == 0.321
    (tmp_path / "configs" / "terrain" / "mygap.yaml").unlink()
    with pytest.raises(ConfigError, match="mygap"):
        compose_config(["terrain=mygap"])
