"""Pictures of one trial, drawn from its files: trial.png (top view) and side.png (side view).

Both are drawn from what a trial folder holds (``trial.json``, ``plan.json``,
``trajectory.npz``; the terrain is rebuilt from ``config.yaml`` and its seed), so that
``locoplan show DIR`` redraws exactly what ``locoplan plan`` drew, and a sweep can draw the
trials it keeps (``sweep --keep``) from the same data.

- ``trial.png``: the walked region only (the CoM path, the feet, the footholds, plus
  :data:`VIEW_MARGIN`), from above: the terrain's heights and its cost map, planned footholds
  (x), actual touch-downs (o), the feet's and the CoM's paths, a red star where the trial
  ended (the CoM) and a red X at the point its detail names (the foot in a gap, ...), titled
  with the reason and the detail. :func:`top_figure` takes an optional second height map
  (``seen_map``, e.g. the map a planner saw through a map-error model), drawn as a panel beside the
true one. - ``side.png``: against x, the terrain profile under the CoM path and under each foot's
  track, the CoM and the soles' heights, planned and actual touch-downs; against time, the CoM
  height, each sole's height with planned (x) and actual (o) touch-downs, trunk roll and pitch.

This module chooses what to draw (the window, the crops, the samples, the marks);
locoplan/plots.py draws it (matplotlib's object API: safe in sweep workers).
"""

from __future__ import annotations

import json
import math
import re
import textwrap
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any, cast

import numpy as np
from numpy.typing import NDArray

from locoplan import plots
from locoplan.errors import LocoplanError

if TYPE_CHECKING:
    from locoplan.plots import Figure
    from locoplan.terrain import CostMap, HeightMap

TRIAL_PNG = "trial.png"
SIDE_PNG = "side.png"
PICTURES = (TRIAL_PNG, SIDE_PNG)
TRIAL_FILES = ("config.yaml", "trial.json", "plan.json", "trajectory.npz")
TRAJ_KEYS = ("time", "com", "base_quat", "legs", "foot_pos", "foot_radius", "touchdown_time",
             "touchdown_leg", "touchdown_pos")
"""The trajectory.npz arrays the pictures need (foot_pos and touchdown_*: since issue 14)."""

VIEW_MARGIN = 0.3  # [m] around the walked region in trial.png and side.png (our choice)
VIEW_MIN_SIZE = (1.6, 1.2)  # [m] smallest window along x, y: a trial that ended at once still
#                             shows the robot's surroundings (HyQ is 1.0 x 0.5 m) (our choice)
MAX_POINTS = 1500  # samples drawn per line at most (evenly spaced; the touch-downs and the end
#                    are drawn exactly): a 10-inch figure shows no more, and drawing stays fast


@dataclass(frozen=True)
class TrialData:
    """What the pictures are drawn from: trial.json, plan.json and trajectory.npz's arrays."""

    trial: dict[str, Any]
    plan: dict[str, Any]
    traj: dict[str, NDArray]


@dataclass(frozen=True)
class EndMark:
    """Where and why the trial ended: the CoM's last recorded position [m] at time t [s];
    ``where``: the point [m] the detail names, if it names one (the foot in a gap, ...)."""

    x: float
    y: float
    z: float
    t: float
    reason: str
    detail: str
    where: tuple[float, float, float] | None = None


_POINT = re.compile(r"\((-?\d+(?:\.\d+)?), (-?\d+(?:\.\d+)?), (-?\d+(?:\.\d+)?)\) m")
"""A point in a trial's ``detail``, as outcome.py writes it: ``(1.52, 0.31, 0.00) m``."""


def _read_json(path: Path) -> dict[str, Any]:
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except OSError as exc:
        raise LocoplanError(str(path), f"cannot read: {exc.strerror or exc}") from None
    except ValueError as exc:
        raise LocoplanError(str(path), f"expected JSON: {exc}") from None
    if not isinstance(data, dict):
        raise LocoplanError(str(path), "expected a JSON object")
    return data


def check_traj(traj: dict[str, NDArray], what: str = "trajectory.npz") -> None:
    """LocoplanError unless ``traj`` has the arrays the pictures need, of matching shapes."""
    for key in TRAJ_KEYS:
        if key not in traj:
            raise LocoplanError(what, f"expected the array '{key}' (written by locoplan since "
                                "issue 14: rerun the trial)")
    n, legs = len(traj["time"]), len(traj["legs"])
    if n == 0:
        raise LocoplanError(what, "expected at least one recorded state")
    shapes = {"com": (n, 3), "base_quat": (n, 4), "foot_pos": (n, legs, 3),
              "touchdown_pos": (len(traj["touchdown_time"]), 3),
              "touchdown_leg": (len(traj["touchdown_time"]),)}
    for key, shape in shapes.items():
        if np.shape(traj[key]) != shape:
            raise LocoplanError(what, f"'{key}' is {np.shape(traj[key])}, expected {shape}")


def load_trial_data(folder: Path) -> TrialData:
    """Read trial.json, plan.json and trajectory.npz of a trial folder (one-line
    LocoplanError naming the folder and the file when one is missing or malformed)."""
    folder = Path(folder)
    if not folder.is_dir():
        raise LocoplanError(f"trial folder '{folder}'", "no such folder")
    missing = [n for n in TRIAL_FILES if not (folder / n).is_file()]
    if missing:
        raise LocoplanError(f"trial folder '{folder}'",
                            f"expected {', '.join(TRIAL_FILES)}; missing {', '.join(missing)}")
    trial, plan = _read_json(folder / "trial.json"), _read_json(folder / "plan.json")
    for key in ("reason", "distance_m"):
        if key not in trial:
            raise LocoplanError(str(folder / "trial.json"), f"expected the field '{key}'")
    if not isinstance(plan.get("footholds"), list):
        raise LocoplanError(str(folder / "plan.json"), "expected a list 'footholds'")
    path = folder / "trajectory.npz"
    try:
        with np.load(path) as z:
            traj = {k: z[k] for k in z.files}
    except (OSError, ValueError) as exc:
        raise LocoplanError(str(path), f"expected a NumPy .npz archive: {exc}") from None
    check_traj(traj, str(path))
    return TrialData(trial, plan, traj)


def roll_pitch(quat: NDArray) -> tuple[NDArray, NDArray]:
    """Roll and pitch [rad] (Z-Y-X Euler angles) of unit quaternions (..., 4) as (w, x, y, z)."""
    q = np.asarray(quat, dtype=float)
    w, x, y, z = q[..., 0], q[..., 1], q[..., 2], q[..., 3]
    roll = np.arctan2(2 * (w * x + y * z), 1 - 2 * (x * x + y * y))
    pitch = np.arcsin(np.clip(2 * (w * y - z * x), -1.0, 1.0))
    return roll, pitch


def end_mark(data: TrialData) -> EndMark:
    """The trial's end: the CoM's last recorded position and time, the reason and detail."""
    com, t = np.asarray(data.traj["com"], float), np.asarray(data.traj["time"], float)
    x, y, z = (float(v) for v in com[-1])
    detail = str(data.trial.get("detail") or "")
    m = _POINT.search(detail)
    where = (float(m[1]), float(m[2]), float(m[3])) if m else None
    return EndMark(x, y, z, float(t[-1]), str(data.trial.get("reason")), detail, where)


def _footholds(plan: dict[str, Any]) -> NDArray:
    """(K, 3) planned footholds [m] of plan.json (x, y, z)."""
    pts = [[f["x"], f["y"], f["z"]] for f in plan.get("footholds", [])]
    return np.array(pts, dtype=float).reshape(-1, 3)


def walked_points(data: TrialData) -> NDArray:
    """(N, 2) every horizontal position the pictures mark: the CoM path, every foot at every
    sample, the actual touch-downs and the planned footholds [m]."""
    tr = data.traj
    return np.concatenate([
        np.asarray(tr["com"], float)[:, :2],
        np.asarray(tr["foot_pos"], float).reshape(-1, 3)[:, :2],
        np.asarray(tr["touchdown_pos"], float).reshape(-1, 3)[:, :2],
        _footholds(data.plan)[:, :2],
    ])


def view_window(data: TrialData, heightmap: HeightMap | None = None,
                margin: float = VIEW_MARGIN,
                min_size: tuple[float, float] = VIEW_MIN_SIZE) -> tuple[float, float, float, float]:
    """``(x0, x1, y0, y1)`` [m]: the box around :func:`walked_points` and the end mark, grown
    by ``margin`` and to at least ``min_size`` (about its centre), then cut to the map's
    extent where that does not cut off a marked point."""
    pts = walked_points(data)
    pts = pts[np.all(np.isfinite(pts), axis=1)]
    end = end_mark(data)
    if math.isfinite(end.x) and math.isfinite(end.y):
        pts = np.vstack([pts, [end.x, end.y]])
    if end.where is not None:
        pts = np.vstack([pts, end.where[:2]])
    lo, hi = pts.min(axis=0) - margin, pts.max(axis=0) + margin
    for i in range(2):
        grow = max(0.0, min_size[i] - (hi[i] - lo[i])) / 2
        lo[i], hi[i] = lo[i] - grow, hi[i] + grow
    if heightmap is not None:
        pmin, pmax = pts.min(axis=0), pts.max(axis=0)
        lo = np.maximum(lo, np.minimum([heightmap.x_min, heightmap.y_min], pmin))
        hi = np.minimum(hi, np.maximum([heightmap.x_max, heightmap.y_max], pmax))
    return float(lo[0]), float(hi[0]), float(lo[1]), float(hi[1])


def _crop(hm: HeightMap, grid: NDArray, win: tuple[float, float, float, float]
          ) -> tuple[NDArray, tuple[float, float, float, float]]:
    """The part of ``grid`` (shaped like hm.z) inside ``win``, and its imshow extent."""
    x0, x1, y0, y1 = win
    r = hm.resolution
    ix0 = int(np.clip(np.floor((x0 - hm.x_min) / r), 0, hm.shape[1] - 1))
    ix1 = int(np.clip(np.ceil((x1 - hm.x_min) / r), ix0, hm.shape[1] - 1))
    iy0 = int(np.clip(np.floor((y0 - hm.y_min) / r), 0, hm.shape[0] - 1))
    iy1 = int(np.clip(np.ceil((y1 - hm.y_min) / r), iy0, hm.shape[0] - 1))
    sub = np.asarray(grid)[iy0:iy1 + 1, ix0:ix1 + 1]
    ext = (hm.x_min + (ix0 - 0.5) * r, hm.x_min + (ix1 + 0.5) * r,
           hm.y_min + (iy0 - 0.5) * r, hm.y_min + (iy1 + 0.5) * r)
    return sub, ext


def _title(data: TrialData, width: int = 110) -> str:
    tr = data.trial
    end = end_mark(data)
    dist = tr.get("distance_m")
    v = tr.get("mean_velocity_mps")
    nums = ", ".join(s for s in (
        f"{dist:.2f} m" if isinstance(dist, (int, float)) else "",
        f"{v:.3f} m/s" if isinstance(v, (int, float)) else "",
        f"seed {tr['seed']}" if "seed" in tr else "") if s)
    head = f"{end.reason} at t={end.t:.2f} s ({nums})"
    if end.detail:
        head += f": {end.detail}"
    return "\n".join(textwrap.wrap(head, width))


def thin(n: int, max_points: int = MAX_POINTS) -> NDArray:
    """Indices of at most ``max_points`` evenly spaced samples of ``n``, first and last kept."""
    if n <= max_points:
        return np.arange(n)
    return np.unique(np.round(np.linspace(0, n - 1, max_points)).astype(int))


def _legs(data: TrialData) -> list[str]:
    return [str(leg) for leg in data.traj["legs"]]


def _end_point(end: EndMark) -> plots.EndPoint:
    return plots.EndPoint(end.x, end.y, end.z, end.t, end.reason, end.where)


def _per_leg(data: TrialData) -> tuple[list[NDArray], list[NDArray]]:
    """Per leg (in the trajectory's order): the planned footholds and the actual touch-downs,
    each (K, 4) rows of x, y, z [m] and the touch-down time t [s] (planned: plan.json's)."""
    fh = data.plan.get("footholds", [])
    td_t = np.asarray(data.traj["touchdown_time"], float)
    td_leg = [str(v) for v in data.traj["touchdown_leg"]]
    td_pos = np.asarray(data.traj["touchdown_pos"], float).reshape(-1, 3)
    planned, actual = [], []
    for leg in _legs(data):
        rows = [[f["x"], f["y"], f["z"], f["t"]] for f in fh if f.get("leg") == leg]
        planned.append(np.array(rows, dtype=float).reshape(-1, 4))
        sel = [j for j, lg in enumerate(td_leg) if lg == leg]
        actual.append(np.column_stack([td_pos[sel], td_t[sel]]))
    return planned, actual


def top_figure(data: TrialData, heightmap: HeightMap, costmap: CostMap | None = None, *,
               seen_map: HeightMap | None = None, seen_label: str = "map the planner saw"
               ) -> Figure:
    """trial.png's figure: the walked window from above, one panel per map, stacked: the true
    heights, then ``seen_map``'s heights if given (any grid; same grey scale as the true one,
    so that where they differ shows), then ``costmap``'s cost if given. Each panel carries
    the feet's and the CoM's paths, planned footholds (x), actual touch-downs (o), the start,
    the goal, the end mark (red star) and the point the trial's detail names (red X)."""
    win = view_window(data, heightmap)
    maps = [(heightmap, heightmap.z)] + ([(seen_map, seen_map.z)] if seen_map is not None else [])
    zs = [_crop(hm, z, win)[0] for hm, z in maps]
    zlo, zhi = float(min(np.min(z) for z in zs)), float(max(np.max(z) for z in zs))
    span = max(zhi - zlo, 0.05)  # [m] flat ground: a scale of 5 cm, not of rounding errors
    # grey: dark low, light high; neither end black or white, so the marks show on both
    hkw = {"cmap": "gray", "vmin": zlo - 0.35 * span, "vmax": zhi + 0.15 * span}
    panels = [plots.Grid(*_crop(heightmap, heightmap.z, win), "terrain", "height [m]", hkw)]
    if seen_map is not None:
        panels.append(plots.Grid(*_crop(seen_map, seen_map.z, win), seen_label, "height [m]",
                                 hkw))
    if costmap is not None:
        panels.append(plots.Grid(*_crop(heightmap, costmap.total, win),
                                 "cost map (0 safe, 1 worst)", "cost [-]",
                                 {"cmap": "magma", "vmin": 0.0, "vmax": 1.0}))
    k = thin(len(data.traj["com"]))
    planned, actual = _per_leg(data)
    return plots.trial_top_figure(plots.TopView(
        panels=panels, window=win, legs=_legs(data),
        planned=[p[:, :2] for p in planned], touchdowns=[a[:, :2] for a in actual],
        feet=np.asarray(data.traj["foot_pos"], float)[k][..., :2],
        com=np.asarray(data.traj["com"], float)[k][:, :2],
        start=heightmap.start, goal_x=heightmap.goal_x, end=_end_point(end_mark(data)),
        title=_title(data)))


def side_figure(data: TrialData, heightmap: HeightMap, fall_angle: float | None = None
                ) -> Figure:
    """side.png's figure (see the module docstring); ``fall_angle`` [rad], the trial's
    ``sim.fall_angle``, is drawn on the roll and pitch panel when the angles come near it."""
    tr = data.traj
    k = thin(len(tr["time"]))
    com = np.asarray(tr["com"], float)[k]
    feet = np.asarray(tr["foot_pos"], float)[k]
    r = float(tr["foot_radius"])
    x0, x1, _, _ = view_window(data, heightmap)
    ground = heightmap.height(com[:, 0], com[:, 1])
    roll, pitch = roll_pitch(np.asarray(tr["base_quat"], float)[k])
    peak = float(np.max(np.abs(np.concatenate([roll, pitch]))))
    planned, actual = _per_leg(data)
    return plots.trial_side_figure(plots.SideView(
        x_window=(x0, x1), t=np.asarray(tr["time"], float)[k], com=com, ground=ground,
        order=np.argsort(com[:, 0], kind="stable"),
        base=min(float(np.min(ground)), float(np.min(feet[..., 2])) - r) - 0.05,
        legs=_legs(data),
        feet=np.stack([feet[..., 0], feet[..., 2] - r], axis=-1),
        feet_ground=np.column_stack([heightmap.height(feet[:, i, 0], feet[:, i, 1])
                                     for i in range(feet.shape[1])]),
        planned=[p[:, [0, 3, 2]] for p in planned], touchdowns=[a[:, [0, 3, 2]] for a in actual],
        roll=roll, pitch=pitch,
        fall_angle=fall_angle if fall_angle is not None and peak > 0.5 * fall_angle else None,
        goal_x=heightmap.goal_x, end=_end_point(end_mark(data)), title=_title(data)))


def _save(fig: Figure, path: Path) -> None:
    """Write the figure's PNG atomically (a temporary file renamed over ``path``)."""
    plots.save_png(fig, path, dpi=plots.TRIAL_DPI)


SEEN_MAP = "map_seen.npz"
"""A trial's last perceived map (errors.map on and the map differing from the truth)."""


def load_seen_map(folder: Path) -> HeightMap | None:
    """The map the planner last saw, from ``folder``'s map_seen.npz; None when there is none."""
    from locoplan.terrain import HeightMap

    path = Path(folder) / SEEN_MAP
    if not path.is_file():
        return None
    try:
        with np.load(path) as f:
            return HeightMap(z=f["z"], resolution=float(f["resolution"]),
                             origin=cast(tuple[float, float], tuple(float(v) for v in f["origin"])),
                             name="seen")
    except (OSError, ValueError, KeyError) as exc:
        raise LocoplanError(str(path), f"expected the npz a trial with map errors writes: {exc}"
                            ) from None


def write_trial_pictures(out_dir: Path, data: TrialData, heightmap: HeightMap,
                         costmap: CostMap | None = None, *, fall_angle: float | None = None,
                         seen_map: HeightMap | None = None) -> list[Path]:
    """Write trial.png and side.png into ``out_dir`` (each atomically); return their paths."""
    out_dir = Path(out_dir)
    check_traj(data.traj)
    top = out_dir / TRIAL_PNG
    _save(top_figure(data, heightmap, costmap, seen_map=seen_map), top)
    side = out_dir / SIDE_PNG
    _save(side_figure(data, heightmap, fall_angle), side)
    return [top, side]


def show_trial(folder: Path, out: Path | None = None) -> list[Path]:
    """``locoplan show``: redraw a trial folder's pictures from its files into ``out``
    (default: the folder). The terrain is rebuilt from its config.yaml, as the trial built it."""
    from locoplan.config import load_yaml
    from locoplan.scenario import Scenario

    folder = Path(folder)
    data = load_trial_data(folder)
    cfg_path = folder / "config.yaml"
    try:
        cfg = load_yaml(str(cfg_path))
        sc = Scenario(cfg)
    except LocoplanError as exc:
        raise LocoplanError(f"{cfg_path}: {exc.what}", exc.message) from None
    except Exception as exc:  # noqa: BLE001 - a config of another version or hand-edited
        msg = " ".join(f"{type(exc).__name__}: {exc}".split())
        raise LocoplanError(str(cfg_path), f"cannot rebuild the trial's scenario: {msg}") from None
    out_dir = folder if out is None else Path(out)
    return write_trial_pictures(out_dir, data, sc.heightmap, sc.costmap,
                                fall_angle=sc.sim.fall_angle,
                                seen_map=load_seen_map(folder))

