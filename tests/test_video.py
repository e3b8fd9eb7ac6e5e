"""`locoplan plan --video`: a real 2 s trial rendered offscreen to trial.mp4, decoded back.

Rendering needs a headless OpenGL (EGL or OSMesa system libraries); where there is none the
rendering tests skip with the CLI's reason, and the error path is still tested.
"""

from __future__ import annotations

import shutil
import subprocess
import sys
from pathlib import Path

import cv2
import numpy as np
import pytest

from locoplan.errors import LocoplanError
from locoplan.sim.video import VIDEO_NAME, frame_indices, render_trial_video

FPS = 30  # the CLI's default frame rate [1/s]
TRIAL_FILES = ("config.yaml", "trajectory.npz", "trial.json", "plan.json")


def _locoplan(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "locoplan.cli", *args],
                          capture_output=True, text=True, timeout=600, check=False)


@pytest.fixture(scope="module")
def trial(tmp_path_factory) -> tuple[Path, subprocess.CompletedProcess]:
    """A 2 s trial on flat ground (1 s standing, 1 s walking), planned with --video."""
    out = tmp_path_factory.mktemp("video") / "trial"
    proc = _locoplan("plan", "terrain=flat", "planner=nominal", "sim.max_time=2",
                     "--out", str(out), "--video")
    return out, proc


@pytest.fixture(scope="module")
def frames(trial) -> list[np.ndarray]:
    out, proc = trial
    if proc.returncode == 2 and "no headless OpenGL" in proc.stderr:
        pytest.skip(proc.stderr.strip().splitlines()[-1])
    assert proc.returncode == 0, proc.stderr
    cap = cv2.VideoCapture(str(out / VIDEO_NAME))
    got = []
    while True:
        ok, f = cap.read()
        if not ok:
            break
        got.append(f)
    cap.release()
    return got


@pytest.mark.slow  # share a rendered trial, ~11 s
def test_video_has_a_frame_every_thirtieth_of_a_second(trial, frames):
    out, proc = trial
    assert f"video -> {out / VIDEO_NAME}" in proc.stdout
    with np.load(out / "trajectory.npz") as z:
        t = z["time"]
    duration = float(t[-1] - t[0])
    assert len(frames) == int(np.floor(duration * FPS + 1e-9)) + 1
    assert abs(len(frames) - duration * FPS) <= 1.0 + 1e-6  # floor(duration * fps) + 1
    assert frames[0].shape == (360, 640, 3)
    for name in TRIAL_FILES:
        assert (out / name).is_file()
    assert not list(out.glob(".*partial*"))


@pytest.mark.slow  # share a rendered trial, ~11 s
def test_frames_show_the_robot_on_the_terrain(frames):
    for f in (frames[0], frames[len(frames) // 2], frames[-1]):
        f = f.astype(int)
        b, r = f[..., 0], f[..., 2]  # OpenCV frames are BGR
        assert f.std() > 15.0  # not one colour
        background = (f.max(axis=-1) < 20).mean()  # MuJoCo's black clear colour
        assert 0.05 < background < 0.95
        # The terrain is brown (r > b) and the robot blue-grey (b > r): both in view.
        assert ((r - b) > 10).mean() > 0.05
        assert ((b - r) > 6).mean() > 0.002
    assert np.abs(frames[0].astype(int) - frames[-1].astype(int)).mean() > 0.5  # it moves


@pytest.mark.slow  # share a rendered trial, ~11 s
def test_no_gl_is_a_one_line_error_and_the_trial_stays(trial, tmp_path):
    out, _ = trial
    d = tmp_path / "trial"
    d.mkdir()
    for name in ("config.yaml", "trajectory.npz"):
        shutil.copy(out / name, d / name)
    with pytest.raises(LocoplanError, match="apt-get install") as err:
        render_trial_video(d, backends=("no-such-gl",))  # MuJoCo rejects it: no backend works
    assert "\n" not in str(err.value)
    assert sorted(p.name for p in d.iterdir()) == ["config.yaml", "trajectory.npz"]


@pytest.mark.slow
def test_video_needs_a_simulation(tmp_path):
    out = tmp_path / "nosim"
    proc = _locoplan("plan", "terrain=flat", "--no-sim", "--video", "--out", str(out))
    assert proc.returncode == 2
    assert proc.stderr.strip() == "error: --video: needs a simulation (drop --no-sim)"
    assert not out.exists()


def test_frames_sample_the_nearest_recorded_state():
    t = np.arange(1, 501) * 0.004  # 250 Hz, 0.004 .. 2.0 s
    idx = frame_indices(t, FPS)
    assert idx.size == int(np.floor((t[-1] - t[0]) * FPS)) + 1
    tf = t[0] + np.arange(idx.size) / FPS
    assert np.all(np.abs(t[idx] - tf) <= 0.002 + 1e-12)
    assert frame_indices(np.array([0.5]), FPS).tolist() == [0]


def test_recorded_joints_go_to_their_named_joints():
    import mujoco

    from locoplan.paths import robot_xml
    from locoplan.sim.video import qpos_from_trajectory

    m = mujoco.MjModel.from_xml_path(str(robot_xml("hyq")))
    legs = ["rh", "lf", "lh", "rf"]  # not the model's order: mapped by name, not by index
    code = np.array([[10 * i + k for i in range(4) for k in range(3)]], dtype=float)
    traj = {"time": np.zeros(1), "base_pos": np.array([[1.0, 2.0, 3.0]]),
            "base_quat": np.array([[1.0, 0.0, 0.0, 0.0]]), "joint_pos": code,
            "legs": np.array(legs)}
    q = qpos_from_trajectory(m, traj)
    assert q.shape == (1, m.nq)
    assert q[0, :7].tolist() == [1.0, 2.0, 3.0, 1.0, 0.0, 0.0, 0.0]
    for i, leg in enumerate(legs):
        for k, j in enumerate(("haa", "hfe", "kfe")):
            assert q[0, m.joint(f"{leg}_{j}_joint").qposadr[0]] == 10 * i + k
