"""A trial's pictures (trial.png, side.png), ``locoplan show``, and what ``sweep --keep`` keeps.

One real trial serves most tests: a 2.5 s trial on flat ground (1 s standing, 1.5 s walking) run
by a one-trial sweep with the default trial function; it ends as timeout, a failure, so the
sweep keeps its plan and pictures. The keep policies themselves are tested with the stand-in
trials of tests/sweep_trials.py (milliseconds each).
"""

from __future__ import annotations

import json
import math
import sys
from pathlib import Path

import cv2
import numpy as np
import pytest
from typer.testing import CliRunner

sys.path.insert(0, str(Path(__file__).resolve().parent))
import sweep_trials as st

from locoplan.config import load_yaml
from locoplan.errors import LocoplanError
from locoplan.experiment.pictures import (
    PICTURES,
    VIEW_MARGIN,
    VIEW_MIN_SIZE,
    TrialData,
    end_mark,
    load_trial_data,
    roll_pitch,
    show_trial,
    top_figure,
    view_window,
    walked_points,
)
from locoplan.experiment.sweep import run_sweep
from locoplan.experiment.trial import Scenario
from locoplan.terrain import HeightMap

KEPT = ("plan.json", *PICTURES)


@pytest.fixture(scope="module")
def kept(tmp_path_factory) -> Path:
    """The folder of a real trial that a sweep kept (it failed: timeout)."""
    out = tmp_path_factory.mktemp("pics") / "sweep"
    s = run_sweep(["terrain=flat", "planner=nominal", "sim.max_time=2.5"], "pics", 1,
                  out_dir=out, jobs=1)
    assert s.ok and s.successes == 0, s
    (folder,) = [p for p in out.iterdir() if p.is_dir()]
    return folder


@pytest.fixture(scope="module")
def scene(kept):
    return Scenario(load_yaml(str(kept / "config.yaml")))


@pytest.mark.slow
def test_a_failed_trial_of_a_sweep_keeps_its_plan_and_pictures(kept):
    for name in (*KEPT, "trajectory.npz", "config.yaml", "trial.json"):
        assert (kept / name).is_file(), name
    rec = json.loads((kept / "trial.json").read_text())
    assert rec["status"] == "ok" and rec["reason"] == "timeout" and rec["success"] is False
    assert rec["keep_ms"] > 0 and "keep_error" not in rec
    plan = json.loads((kept / "plan.json").read_text())
    assert len(plan["planning_ms"]) == rec["replans"]
    assert not list(kept.glob(".*.tmp"))  # atomic writes leave no temporaries
    top, side = (cv2.imread(str(kept / n)) for n in PICTURES)  # whole PNGs, OpenCV reads them
    assert side.shape[:2] == (1000, 1000)  # 10 x 10 in at 100 pixels per inch
    assert top.shape[1] == 1000 and top.shape[0] > 400  # 10 in wide; two panels stacked


@pytest.mark.slow
def test_show_redraws_exactly_what_the_sweep_kept(kept, tmp_path):
    from locoplan.cli import app

    r = CliRunner().invoke(app, ["show", str(kept), "--out", str(tmp_path / "again")])
    assert r.exit_code == 0, r.output
    assert r.output.split() == [str(tmp_path / "again" / n) for n in PICTURES]
    for name in PICTURES:  # the same files, byte for byte: drawn from the same data
        assert (tmp_path / "again" / name).read_bytes() == (kept / name).read_bytes(), name


@pytest.mark.slow
def test_the_touchdowns_logged_are_where_the_feet_were_then(kept):
    data = load_trial_data(kept)
    tr = data.traj
    t, feet, r = tr["time"], tr["foot_pos"], float(tr["foot_radius"])
    plan = data.plan["footholds"]
    n = len(tr["touchdown_time"])
    assert n > 0 and len(plan) - n in (0, 1)  # one per swing; the last may be in the air
    assert list(tr["touchdown_leg"]) == [f["leg"] for f in plan[:n]]
    assert np.all(np.diff(tr["touchdown_time"]) > 0)
    legs = list(tr["legs"])
    for when, leg, pos in zip(tr["touchdown_time"], tr["touchdown_leg"], tr["touchdown_pos"],
                              strict=True):
        i = int(np.argmin(np.abs(t - when)))
        assert abs(t[i] - when) < 0.01
        foot = feet[i, legs.index(leg)]
        assert np.linalg.norm(foot[:2] - pos[:2]) < 0.01
        assert foot[2] - r == pytest.approx(pos[2], abs=0.01)
        assert abs(pos[2]) < 0.01  # flat ground at z = 0


@pytest.mark.slow
def test_the_zoomed_window_holds_the_walked_path_and_the_end(kept, scene):
    data = load_trial_data(kept)
    hm = scene.heightmap
    x0, x1, y0, y1 = view_window(data, hm)
    pts = walked_points(data)
    com = data.traj["com"]
    assert len(pts) >= len(com) * 5  # the CoM path and the four feet at every sample
    assert np.all((pts[:, 0] >= x0) & (pts[:, 0] <= x1) & (pts[:, 1] >= y0) & (pts[:, 1] <= y1))
    end = end_mark(data)
    assert (end.x, end.y, end.z) == tuple(float(v) for v in com[-1])
    assert end.t == pytest.approx(2.5, abs=0.01) and end.reason == "timeout"
    assert x0 <= end.x <= x1 and y0 <= end.y <= y1
    assert x1 - x0 < 0.5 * hm.size[0]  # zoomed: 1.5 s of walking of a 5 m map
    assert x0 >= hm.x_min and x1 <= hm.x_max and y0 >= hm.y_min and y1 <= hm.y_max


def _data(com_xy, reason="fell") -> TrialData:
    com = np.column_stack([com_xy, np.full(len(com_xy), 0.5)])
    n = len(com)
    feet = com[:, None, :] + np.array([[0.35, 0.2, -0.5], [-0.35, -0.2, -0.5]])
    return TrialData(
        {"reason": reason, "detail": "trunk 0.2 m above the ground", "distance_m": 1.0},
        {"footholds": []},
        {"time": np.arange(n) * 0.1, "com": com, "base_quat": np.tile([1.0, 0, 0, 0], (n, 1)),
         "legs": np.array(["lf", "rh"]), "foot_pos": feet, "foot_radius": 0.02,
         "touchdown_time": np.zeros(0), "touchdown_leg": np.zeros(0, dtype=str),
         "touchdown_pos": np.zeros((0, 3))})


def test_window_is_the_walked_box_plus_the_margin_or_the_smallest_size():
    data = _data(np.array([[0.0, 0.0], [3.0, 0.1]]))
    x0, x1, y0, y1 = view_window(data)
    # feet at +-0.35 m in x, +-0.2 m in y of the CoM
    assert (x0, x1) == pytest.approx((-0.35 - VIEW_MARGIN, 3.35 + VIEW_MARGIN))
    assert (y1 - y0) == pytest.approx(max(VIEW_MIN_SIZE[1], 0.5 + 2 * VIEW_MARGIN))
    x0, x1, y0, y1 = view_window(_data(np.array([[1.0, 2.0]])), margin=0.0)
    assert (x0, x1) == pytest.approx((1.0 - VIEW_MIN_SIZE[0] / 2, 1.0 + VIEW_MIN_SIZE[0] / 2))
    assert (y0 + y1) / 2 == pytest.approx(2.0)
    hm = HeightMap(np.zeros((51, 201)), 0.02, origin=(-1.0, -0.5))  # x -1..3, y -0.5..0.5 m
    x0, x1, y0, y1 = view_window(data, hm)
    assert (x0, y0, y1) == pytest.approx((-0.35 - VIEW_MARGIN, -0.5, 0.5))  # cut to the map
    assert x1 == pytest.approx(3.35)  # but not across a marked point (a foot off the map)


def test_the_point_a_detail_names_is_marked_and_in_the_window():
    data = _data(np.array([[0.0, 0.0], [1.0, 0.0]]))
    assert end_mark(data).where is None  # "trunk 0.2 m above the ground": no point
    gap = TrialData({**data.trial, "reason": "stepped_in_gap",
                     "detail": "lf foot in a gap at (1.96, 0.98, -0.24) m"}, data.plan, data.traj)
    end = end_mark(gap)
    assert end.where == (1.96, 0.98, -0.24) and (end.x, end.y) == (1.0, 0.0)
    x0, x1, y0, y1 = view_window(gap)
    assert x1 == pytest.approx(1.96 + VIEW_MARGIN) and y1 == pytest.approx(0.98 + VIEW_MARGIN)
    assert x0 <= end.x <= x1 and y0 <= end.y <= y1


def test_roll_and_pitch_of_known_rotations():
    a, b = 0.3, -0.2
    q = np.array([[math.cos(a / 2), math.sin(a / 2), 0, 0],
                  [math.cos(b / 2), 0, math.sin(b / 2), 0]])
    roll, pitch = roll_pitch(q)
    np.testing.assert_allclose(roll, [a, 0.0], atol=1e-12)
    np.testing.assert_allclose(pitch, [0.0, b], atol=1e-12)


def test_a_seen_map_is_drawn_as_a_panel_beside_the_true_one():
    hm = HeightMap(np.zeros((51, 201)), 0.02, origin=(-1.0, -0.5))
    seen = HeightMap(np.full((51, 201), 0.05), 0.02, origin=(-1.0, -0.5))
    data = _data(np.array([[0.0, 0.0], [1.0, 0.0]]))

    def panels(fig):
        return [ax.get_title(loc="left") for ax in fig.axes if ax.images]

    assert len(panels(top_figure(data, hm))) == 1
    titles = panels(top_figure(data, hm, seen_map=seen))
    assert len(titles) == 2 and titles[1].startswith("map the planner saw")


@pytest.mark.slow
def test_show_needs_the_trial_files_one_line_exit_2(kept, tmp_path):
    from locoplan.cli import app

    runner = CliRunner()
    (tmp_path / "part").mkdir()
    (tmp_path / "part" / "trial.json").write_text("{}")
    old = tmp_path / "old"
    old.mkdir()
    for name in ("config.yaml", "trial.json", "plan.json"):
        (old / name).write_bytes((kept / name).read_bytes())
    with np.load(kept / "trajectory.npz") as z:  # a trial recorded before foot positions were
        np.savez(old / "trajectory.npz", **{k: z[k] for k in z.files if k != "foot_pos"})
    cases = [(tmp_path / "nowhere", "no such folder"),
             (tmp_path / "part", "missing config.yaml, plan.json, trajectory.npz"),
             (old, "expected the array 'foot_pos'")]
    for folder, needle in cases:
        r = runner.invoke(app, ["show", str(folder), "--out", str(tmp_path / "o")])
        assert r.exit_code == 2, r.output
        lines = r.output.strip().splitlines()
        assert len(lines) == 1 and lines[0].startswith("error: ") and needle in lines[0]
        assert not (tmp_path / "o").exists()
    with pytest.raises(LocoplanError, match="foot_pos"):
        show_trial(old)
    assert not any((old / n).exists() for n in PICTURES)


@pytest.fixture
def configs(tmp_path, monkeypatch):
    root = st.make_config_tree(tmp_path / "configs")
    monkeypatch.setattr("locoplan.config.config_dirs", lambda: [root])
    return root


def _folders(out: Path) -> list[Path]:
    return sorted(p for p in out.iterdir() if p.is_dir())


def _record(folder: Path) -> dict:
    return json.loads((folder / "trial.json").read_text())


def _kept(out: Path) -> dict[int, bool]:
    """seed -> whether its folder holds every file the stand-in keeps."""
    got = {}
    for d in _folders(out):
        rec = _record(d)
        files = [(d / n).is_file() for n in ("plan.json", "trial.png")]
        assert all(files) or not any(files)
        assert ("keep_ms" in rec) == files[0]
        got[rec["seed"]] = files[0]
    return got


@pytest.mark.parametrize("keep", ["failures", "all", "none"])
def test_keep_policy_chooses_whose_files_are_kept(configs, tmp_path, keep):
    out = tmp_path / keep
    s = run_sweep(["terrain=gap"], keep, 2, out_dir=out, jobs=2, trial_fn=st.fn("keeping"),
                  keep=keep)
    assert s.ok
    success = {r["seed"]: r["success"] for r in map(_record, _folders(out))}
    assert success == {0: True, 1: False}  # the stand-in's outcomes of seeds 0 and 1
    want = {"failures": {s: not ok for s, ok in success.items()},
            "all": dict.fromkeys(success, True), "none": dict.fromkeys(success, False)}[keep]
    assert _kept(out) == want


@pytest.mark.slow
def test_a_rerun_trial_leaves_no_files_of_its_earlier_attempt(configs, tmp_path):
    out = tmp_path / "r"
    run_sweep(["terrain=gap"], "r", 3, out_dir=out, jobs=2, trial_fn=st.fn("keeping"),
              keep="all")
    ok = [d for d in _folders(out) if _record(d)["success"]]  # seeds 0 and 2
    (ok[0] / "trial.json").unlink()  # as if killed before it was recorded
    s = run_sweep(["terrain=gap"], "r", 3, out_dir=out, resume=True,
                  trial_fn=st.fn("keeping"), keep="failures")
    assert s.ran == 1
    assert not (ok[0] / "plan.json").exists() and not (ok[0] / "trial.png").exists()
    assert (ok[1] / "plan.json").exists()  # not rerun: kept as it was


def test_a_keep_that_fails_costs_the_files_not_the_trial(configs, tmp_path):
    out = tmp_path / "e"
    s = run_sweep(["terrain=gap"], "e", 1, out_dir=out, trial_fn=st.fn("keep_fails"),
                  keep="all")
    assert s.ok
    for d in _folders(out):
        rec = _record(d)
        assert rec["status"] == "ok" and rec["keep_error"] == "RuntimeError: no pictures today"


def test_a_bad_keep_policy_is_refused(configs, tmp_path, cli):
    r = cli("sweep", "--name", "x", "--out", tmp_path / "x", "--keep", "some",
            "--trial-fn", st.fn("keeping"))
    assert r.exit_code == 2 and "--keep" in r.stderr
    assert not (tmp_path / "x").exists()
