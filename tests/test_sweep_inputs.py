"""Sweep inputs over the real configs: every grid point checked as `plan` checks it before
anything runs, image terrains swept by path, trial identity following the terrain file's
contents, the sweep name from --out. Trials are stand-ins (tests/sweep_trials.py)."""

from __future__ import annotations

import json
import sys
from pathlib import Path

import cv2
import numpy as np
import pytest
import yaml

sys.path.insert(0, str(Path(__file__).resolve().parent))
import sweep_trials as st


def _image(path: Path, z_max: float, value: int = 40) -> Path:
    """A flat 2 x 1.2 m grayscale PNG with a sidecar giving its z_max."""
    cv2.imwrite(str(path), np.full((61, 101), value, np.uint8))
    path.with_suffix(".yaml").write_text(yaml.safe_dump({"z_max": z_max}))
    return path


@pytest.mark.slow
def test_a_bad_value_in_any_grid_point_is_one_line_exit_2_nothing_written(cli, tmp_path):
    out = tmp_path / "x"
    # the real trial function: its checks (the terrain is built) run before any trial
    r = cli("sweep", "terrain=gap", "terrain.gap_width=0.1,-0.2", "--name", "x", "--out", out)
    assert r.exit_code == 2, r.output
    assert r.stderr.strip().splitlines() == [
        ("error: terrain.gap_width: expected a positive number, got -0.2 "
         "(grid point terrain.gap_width=-0.2)")]
    assert not out.exists()


def test_a_bad_seed_in_a_grid_point_exits_2(cli, tmp_path):
    r = cli("sweep", "terrain=stepping_stones", "terrain.seed=1,-1", "--name", "x",
            "--out", tmp_path / "x", "--trial-fn", st.fn("terrain_echo"))
    assert r.exit_code == 2 and "override 'terrain.seed=-1'" in r.stderr
    assert not (tmp_path / "x").exists()


def test_a_trial_functions_own_checks_run_on_every_point(cli, tmp_path, monkeypatch):
    root = st.make_config_tree(tmp_path / "configs")
    monkeypatch.setattr("locoplan.config.config_dirs", lambda: [root])
    r = cli("sweep", "terrain.width=0.1,-0.2", "--name", "x", "--out", tmp_path / "x",
            "--trial-fn", st.fn("checked"))
    assert r.exit_code == 2
    assert r.stderr.strip() == ("error: terrain.width: expected a width >= 0, got -0.2 "
                                "(grid point terrain.width=-0.2)")
    assert not (tmp_path / "x").exists()


@pytest.mark.slow
def test_image_terrains_are_swept_by_path_each_with_its_sidecar(cli, tmp_path):
    a, b = _image(tmp_path / "a.png", 0.1), _image(tmp_path / "b.png", 0.2)
    out = tmp_path / "img"
    r = cli("sweep", "terrain=image", f"terrain.path={a},{b}", "--name", "img", "--out", out,
            "--trial-fn", st.fn("terrain_echo"))
    assert r.exit_code == 0, r.output
    got = {}
    for d in sorted(p for p in out.iterdir() if p.is_dir()):
        cfg = yaml.safe_load((d / "config.yaml").read_text())
        rec = json.loads((d / "trial.json").read_text())
        assert rec["terrain_path"] == cfg["terrain"]["path"]
        got[d.name.split("-")[0]] = (cfg["terrain"]["path"], cfg["terrain"]["z_max"])
    assert got == {"a.png": (str(a), 0.1), "b.png": (str(b), 0.2)}


def test_a_missing_image_in_the_list_is_named(cli, tmp_path):
    a = _image(tmp_path / "a.png", 0.1)
    r = cli("sweep", "terrain=image", f"terrain.path={a},nothere.png", "--name", "img",
            "--out", tmp_path / "img", "--trial-fn", st.fn("terrain_echo"))
    assert r.exit_code == 2
    (line,) = r.stderr.strip().splitlines()
    assert line.startswith("error: terrain.path 'nothere.png': expected an existing file")
    assert not (tmp_path / "img").exists()


@pytest.mark.slow
def test_an_edited_terrain_file_runs_again_on_resume(cli, tmp_path):
    a = _image(tmp_path / "a.png", 0.1)
    args = ("sweep", "terrain=image", f"terrain.path={a}", "--name", "img",
            "--out", tmp_path / "img", "--trial-fn", st.fn("terrain_echo"))
    assert cli(*args).exit_code == 0
    r = cli(*args, "--resume")
    assert "1 trials (1 already done, 0 run)" in r.stderr  # unchanged file: kept
    _image(a, 0.1, value=90)  # same path and sidecar, other pixels
    r = cli(*args, "--resume")
    assert r.exit_code == 0 and "1 trials (0 already done, 1 run)" in r.stderr
    assert len([p for p in (tmp_path / "img").iterdir() if p.is_dir()]) == 2
    # the rerun supersedes the stale trial: one row per grid point and seed, the new one
    import csv

    rows = list(csv.DictReader((tmp_path / "img" / "trials.csv").open()))
    assert len(rows) == 1
    assert r.exit_code == 0 and cli("report", tmp_path / "img").exit_code == 0
    table = list(csv.DictReader((tmp_path / "img" / "report.csv").open()))
    assert [row["trials"] for row in table] == ["1"]


@pytest.mark.slow
def test_the_sweep_is_named_after_its_out_folder(cli, tmp_path):
    out = tmp_path / "my-gaps"
    r = cli("sweep", "terrain=gap", "terrain.gap_width=0.1,0.2", "--out", out,
            "--trial-fn", st.fn("terrain_echo"))
    assert r.exit_code == 0, r.output
    assert yaml.safe_load((out / "sweep.yaml").read_text())["name"] == "my-gaps"
    r = cli("sweep", "terrain=gap", "--trial-fn", st.fn("terrain_echo"))
    assert r.exit_code == 2 and "--name" in r.stderr  # neither --name nor --out nor --preset


@pytest.mark.slow
def test_an_unquoted_non_ascii_path_says_to_quote_it_and_quoted_it_sweeps(cli, tmp_path):
    a = _image(tmp_path / "héight.png", 0.1)
    b = _image(tmp_path / "b.png", 0.2)
    out = tmp_path / "img"
    r = cli("sweep", "terrain=image", f"terrain.path={a},{b}", "--name", "img", "--out", out,
            "--trial-fn", st.fn("terrain_echo"))
    assert r.exit_code == 2
    (line,) = r.stderr.strip().splitlines()  # was Hydra's LexerNoViableAltException, no hint
    assert line.startswith(f"error: override 'terrain.path={a},{b}': ")
    assert f"""only in a quoted value: write 'terrain.path="{a},{b}"'""" in line
    assert not out.exists()
    r = cli("sweep", "terrain=image", f'terrain.path="{a}",{b}', "--name", "img", "--out", out,
            "--trial-fn", st.fn("terrain_echo"))
    assert r.exit_code == 0, r.output
    paths = {json.loads(p.read_text())["terrain_path"] for p in out.glob("*/trial.json")}
    assert paths == {str(a), str(b)}


@pytest.mark.slow
def test_a_large_grid_counts_its_checks_and_a_bad_last_point_is_still_the_last_line(cli,
                                                                                     tmp_path):
    """Issue 11: a 1000-point grid validated silently for minutes. The checks before any trial
    runs print their count (a line a tenth off a terminal); an error ends the output alone."""
    out = tmp_path / "x"
    widths = [f"0.{i:02d}" for i in range(10, 19)] + ["-0.2"]  # the 10th point is bad
    r = cli("sweep", "terrain=gap", f"terrain.gap_width={','.join(widths)}", "--seeds", "2",
            "--name", "x", "--out", out)
    assert r.exit_code == 2, r.output
    lines = r.stderr.strip().splitlines()
    assert lines[:-1] == [f"checking the grid before any trial runs: {i}/10 points x 2 seeds"
                          for i in range(1, 10)]
    assert lines[-1].startswith("error: terrain.gap_width: expected a positive number")
    assert not out.exists()


@pytest.mark.slow
def test_a_large_grid_checked_then_run(cli, tmp_path, monkeypatch):
    root = st.make_config_tree(tmp_path / "configs")
    monkeypatch.setattr("locoplan.config.config_dirs", lambda: [root])
    widths = ",".join(f"0.{i}" for i in range(10))
    r = cli("sweep", f"terrain.width={widths}", "--name", "x", "--out", tmp_path / "x",
            "--trial-fn", st.fn("fake"))
    assert r.exit_code == 0, r.output
    lines = r.stderr.splitlines()
    checked = lines.index("checking the grid before any trial runs: 10/10 points")
    assert checked < next(i for i, ln in enumerate(lines) if "trials |" in ln)
    assert len(list((tmp_path / "x").glob("*/trial.json"))) == 10
