"""An MP4 of a trial, rendered offscreen (headless OpenGL: EGL, else OSMesa).

MuJoCo chooses its OpenGL backend once, from the environment variable ``MUJOCO_GL``, when
``mujoco`` is first imported; the process that ran the trial has imported it long before. So a
trial's video is rendered in a fresh process: :func:`render_trial_video` (called by
``locoplan plan --video``) runs ``python -m locoplan.sim.video TRIAL_DIR`` with ``MUJOCO_GL=egl``,
then ``osmesa``. The child rebuilds the scene from the trial's ``config.yaml`` (same seed, same
terrain), replays ``trajectory.npz`` and writes ``trial.mp4`` beside them.

Child exit codes: 0 written; 2 bad input (a LocoplanError: missing or malformed trial files);
3 this OpenGL backend is unavailable (try the next one); anything else is a crash.

:func:`render_video` is the renderer itself; call it directly only in a process whose
``MUJOCO_GL`` was set before ``import mujoco``.
"""

from __future__ import annotations

import argparse
import copy
import json
import os
import subprocess
import sys
import time
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

from locoplan.errors import LocoplanError

if TYPE_CHECKING:
    import mujoco

VIDEO_NAME = "trial.mp4"
BACKENDS = ("egl", "osmesa")
"""Headless OpenGL backends, in the order tried."""
EXIT_BAD_INPUT = 2
EXIT_NO_GL = 3
INSTALL_HINT = (
    "no headless OpenGL (EGL or OSMesa) on this machine; install the system libraries, e.g. "
    "'apt-get install libegl1 libopengl0 libgl1-mesa-dri' (EGL) or 'apt-get install libosmesa6'"
)
FOURCC = "mp4v"
"""MPEG-4 Part 2: the encoder OpenCV's pip wheels ship (their FFmpeg has no H.264 encoder)."""
LEG_JOINTS = ("haa", "hfe", "kfe")

# Camera: tracks the robot's CoM from behind and to the right, looking down (our choice).
CAMERA_DISTANCE = 3.0  # [m]
CAMERA_AZIMUTH = 45.0  # [deg] 0 looks along +x (walking direction), 90 along +y
CAMERA_ELEVATION = -20.0  # [deg] negative looks down


def frame_indices(times: NDArray, fps: int) -> NDArray:
    """Sample indices of the frames: at ``times[0] + k / fps`` [s], the nearest recorded state.

    ``times`` [s] must be increasing; there are ``floor(duration * fps) + 1`` frames.
    """
    times = np.asarray(times, dtype=float)
    if times.size == 0:
        return np.zeros(0, dtype=int)
    n = int(np.floor((times[-1] - times[0]) * fps + 1e-9)) + 1
    tf = times[0] + np.arange(n) / fps
    hi = np.clip(np.searchsorted(times, tf), 1, max(times.size - 1, 1))
    lo = hi - 1
    if times.size == 1:
        return np.zeros(n, dtype=int)
    return np.where(np.abs(times[hi] - tf) < np.abs(tf - times[lo]), hi, lo)


def _camera(model: mujoco.MjModel, track_body: str) -> mujoco.MjvCamera:
    import mujoco

    body = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, track_body)
    if body < 0:
        raise LocoplanError(f"track_body '{track_body}'", "expected a body of the model")
    cam = mujoco.MjvCamera()
    cam.type = mujoco.mjtCamera.mjCAMERA_TRACKING
    cam.trackbodyid = body
    cam.distance = CAMERA_DISTANCE
    cam.azimuth = CAMERA_AZIMUTH
    cam.elevation = CAMERA_ELEVATION
    return cam


def render_video(
    model: mujoco.MjModel,
    times: np.ndarray,
    qpos: np.ndarray,
    path: Path,
    fps: int = 30,
    width: int = 640,
    height: int = 360,
    track_body: str = "trunk",
) -> Path:
    """Replay recorded states into an MP4 at ``path`` and return ``path``.

    Args:
        model: the scene (robot and terrain); not modified (a copy gets a brighter headlight
            and an offscreen buffer of at least width x height).
        times: (T,) increasing sample times [s].
        qpos: (T, model.nq) MuJoCo positions at those times (free joint: [m] and a w-x-y-z
            quaternion; hinges [rad]).
        path: output file, ``.mp4``; written whole or not at all.
        fps: frame rate [1/s]; frame k shows the recorded state nearest ``times[0] + k / fps``.
        width, height: frame size [pixels].
        track_body: the camera follows this body's subtree CoM from the side-rear.

    Raises LocoplanError for inputs of the wrong shape, RuntimeError if the written file does
    not decode to the frames written. Needs a working OpenGL (``MUJOCO_GL`` set before
    ``import mujoco``; see the module docstring).
    """
    import cv2
    import mujoco

    times = np.asarray(times, dtype=float)
    qpos = np.asarray(qpos, dtype=float)
    if qpos.ndim != 2 or qpos.shape != (times.size, model.nq) or times.size == 0:
        raise LocoplanError(
            f"qpos {qpos.shape}, times {times.shape}",
            f"expected T >= 1 rows of nq={model.nq} positions and T times",
        )
    if np.any(np.diff(times) <= 0):
        raise LocoplanError("times", "expected increasing sample times")
    path = Path(path)
    m = copy.copy(model)
    m.vis.global_.offwidth = max(int(m.vis.global_.offwidth), width)
    m.vis.global_.offheight = max(int(m.vis.global_.offheight), height)
    if m.nlight == 0:  # MuJoCo's default headlight alone leaves the scene dim (our values)
        m.vis.headlight.ambient[:] = 0.35
        m.vis.headlight.diffuse[:] = 0.6
        m.vis.headlight.specular[:] = 0.1
    d = mujoco.MjData(m)
    cam = _camera(m, track_body)
    idx = frame_indices(times, fps)
    tmp = path.with_name(f".{path.stem}.partial{path.suffix}")
    writer = cv2.VideoWriter(str(tmp), cv2.VideoWriter.fourcc(*FOURCC), fps, (width, height))
    try:
        if not writer.isOpened():
            raise RuntimeError(f"OpenCV cannot open a '{FOURCC}' video writer for {tmp}")
        with mujoco.Renderer(m, height, width) as renderer:
            for i in idx:
                d.qpos[:] = qpos[i]
                mujoco.mj_kinematics(m, d)
                mujoco.mj_comPos(m, d)  # subtree CoM, which the tracking camera looks at
                renderer.update_scene(d, cam)
                writer.write(cv2.cvtColor(renderer.render(), cv2.COLOR_RGB2BGR))
        writer.release()
        n = count_frames(tmp)
        if n != idx.size:
            raise RuntimeError(f"{tmp} decodes to {n} frames, expected {idx.size}")
        tmp.replace(path)
    finally:
        writer.release()
        tmp.unlink(missing_ok=True)
    return path


def count_frames(path: Path) -> int:
    """The number of frames OpenCV decodes from the video at ``path`` (0 if unreadable)."""
    import cv2

    cap = cv2.VideoCapture(str(path))
    n = 0
    try:
        while cap.isOpened() and cap.grab():
            n += 1
    finally:
        cap.release()
    return n


def qpos_from_trajectory(model: mujoco.MjModel, traj: dict, track_body: str = "trunk") -> NDArray:
    """(T, nq) MuJoCo qpos from a trial's trajectory.npz arrays, mapped by joint name.

    ``base_pos`` (T, 3) [m] and ``base_quat`` (T, 4) (w, x, y, z) go to the free joint of
    ``track_body``; ``joint_pos`` (T, 3 * legs) [rad], leg-major in ``legs`` order with HAA,
    HFE, KFE per leg, to the joints ``<leg>_<haa|hfe|kfe>_joint``.
    """
    import mujoco

    for key in ("time", "base_pos", "base_quat", "joint_pos", "legs"):
        if key not in traj:
            raise LocoplanError("trajectory.npz", f"expected the array '{key}'")
    n = len(traj["time"])
    legs = [str(leg) for leg in traj["legs"]]
    joint_pos = np.asarray(traj["joint_pos"], dtype=float)
    if joint_pos.shape != (n, 3 * len(legs)):
        raise LocoplanError(
            "trajectory.npz", f"joint_pos is {joint_pos.shape}, expected ({n}, {3 * len(legs)})"
        )
    body = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, track_body)
    free = [
        j for j in range(model.njnt)
        if model.jnt_type[j] == mujoco.mjtJoint.mjJNT_FREE and model.jnt_bodyid[j] == body
    ]
    if not free:
        raise LocoplanError(f"body '{track_body}'", "expected a free joint (the floating base)")
    q = np.tile(model.qpos0, (n, 1))
    a = int(model.jnt_qposadr[free[0]])
    q[:, a:a + 3] = traj["base_pos"]
    q[:, a + 3:a + 7] = traj["base_quat"]
    for i, leg in enumerate(legs):
        for k, j in enumerate(LEG_JOINTS):
            jid = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, f"{leg}_{j}_joint")
            if jid < 0:
                raise LocoplanError("trajectory.npz", f"leg '{leg}': no joint {leg}_{j}_joint")
            q[:, model.jnt_qposadr[jid]] = joint_pos[:, 3 * i + k]
    return q


def write_trial_video(
    trial_dir: Path, fps: int = 30, width: int = 640, height: int = 360
) -> Path:
    """Render ``trial_dir/trial.mp4`` from the trial's config.yaml and trajectory.npz.

    The scene is rebuilt from the config (the terrain from its seed, as the trial built it).
    Needs a working OpenGL in this process (see the module docstring).
    """
    from omegaconf import OmegaConf

    from locoplan.scenario import Scenario
    from locoplan.sim.mujoco_sim import build_model

    trial_dir = Path(trial_dir)
    cfg_path, traj_path = trial_dir / "config.yaml", trial_dir / "trajectory.npz"
    for p in (cfg_path, traj_path):
        if not p.is_file():
            raise LocoplanError(f"trial folder '{trial_dir}'", f"expected {p.name}")
    cfg = OmegaConf.load(cfg_path)
    OmegaConf.set_readonly(cfg, True)
    OmegaConf.set_struct(cfg, True)
    sc = Scenario(cfg)
    model = build_model(sc.robot, sc.heightmap, sc.sim.dt, terrain_geoms=sc.sim.terrain_geoms)
    with np.load(traj_path) as z:
        traj = {k: z[k] for k in z.files}
    if len(traj.get("time", ())) == 0:
        raise LocoplanError(str(traj_path), "expected at least one recorded state")
    qpos = qpos_from_trajectory(model, traj)
    return render_video(model, traj["time"], qpos, trial_dir / VIDEO_NAME, fps, width, height)


def _last_line(text: str) -> str:
    lines = [ln.strip() for ln in text.strip().splitlines() if ln.strip()]
    return lines[-1] if lines else "no output"


def render_trial_video(
    trial_dir: Path,
    fps: int = 30,
    width: int = 640,
    height: int = 360,
    backends: Sequence[str] = BACKENDS,
    timeout: float | None = None,
) -> Path:
    """Write ``trial_dir/trial.mp4`` in a fresh process per backend (EGL, then OSMesa).

    ``timeout`` [s] bounds one attempt (default: 120 s plus 1 s per frame). Raises a one-line
    LocoplanError naming the system packages to install if no backend has a working OpenGL,
    or the child's error if rendering fails; the trial's other files are never touched.
    """
    trial_dir = Path(trial_dir)
    if timeout is None:
        try:
            with np.load(trial_dir / "trajectory.npz") as z:
                t = z["time"]
            duration = float(t[-1] - t[0]) if t.size else 0.0
        except (OSError, KeyError, ValueError):
            duration = 0.0
        timeout = 120.0 + duration * fps
    cmd = [sys.executable, "-m", "locoplan.sim.video", str(trial_dir),
           "--fps", str(fps), "--width", str(width), "--height", str(height)]
    failures: list[str] = []
    no_gl = True
    for backend in backends:
        env = {**os.environ, "MUJOCO_GL": backend}
        env.pop("PYOPENGL_PLATFORM", None)  # mujoco sets it to match MUJOCO_GL
        try:
            proc = subprocess.run(cmd, env=env, capture_output=True, text=True,
                                  timeout=timeout, check=False)
        except subprocess.TimeoutExpired:
            failures.append(f"{backend}: timed out after {timeout:.0f} s")
            no_gl = False
            continue
        if proc.returncode == 0:
            return trial_dir / VIDEO_NAME
        msg = _last_line(proc.stderr)
        if proc.returncode == EXIT_BAD_INPUT:
            raise LocoplanError("--video", msg.removeprefix("error: "))
        if proc.returncode != EXIT_NO_GL:
            no_gl = False
        failures.append(f"{backend}: {msg} (exit {proc.returncode})")
    if no_gl:
        raise LocoplanError("--video", INSTALL_HINT)
    raise LocoplanError("--video", "rendering failed: " + "; ".join(failures))


def probe_gl() -> None:
    """Create and use a tiny offscreen renderer; raises whatever the OpenGL backend raises.

    Imports mujoco, so call it before anything else imports it (``MUJOCO_GL`` decides)."""
    import mujoco

    m = mujoco.MjModel.from_xml_string("<mujoco><worldbody><geom size='1'/></worldbody></mujoco>")
    with mujoco.Renderer(m, 8, 8) as r:
        r.update_scene(mujoco.MjData(m))
        r.render()


def main(argv: Sequence[str] | None = None) -> int:
    """``python -m locoplan.sim.video TRIAL_DIR``: see the module docstring for exit codes."""
    ap = argparse.ArgumentParser(prog="python -m locoplan.sim.video", description=__doc__)
    ap.add_argument("trial_dir", type=Path)
    ap.add_argument("--fps", type=int, default=30)
    ap.add_argument("--width", type=int, default=640)
    ap.add_argument("--height", type=int, default=360)
    args = ap.parse_args(argv)
    os.environ.setdefault("MUJOCO_GL", BACKENDS[0])
    gl = os.environ["MUJOCO_GL"]
    try:
        probe_gl()
    except Exception as exc:  # noqa: BLE001 - any failure here means: this backend cannot render
        what = " ".join(f"{type(exc).__name__}: {exc}".split())
        print(f"MUJOCO_GL={gl} unavailable: {what[:300]}", file=sys.stderr)
        return EXIT_NO_GL
    t0 = time.perf_counter()
    try:
        path = write_trial_video(args.trial_dir, args.fps, args.width, args.height)
    except LocoplanError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return EXIT_BAD_INPUT
    wall = time.perf_counter() - t0  # [s] scene rebuild, rendering, encoding and the check
    import cv2

    cap = cv2.VideoCapture(str(path))
    n = int(cap.get(cv2.CAP_PROP_FRAME_COUNT))
    cap.release()
    print(json.dumps({"path": str(path), "frames": n, "backend": gl, "wall_s": round(wall, 3),
                      "frames_per_s": round(n / wall, 1)}))
    return 0


if __name__ == "__main__":
    sys.exit(main())
