"""Checks on terrain inputs: config values and the finished HeightMap.

Every failure raises :class:`~locoplan.errors.TerrainError` with ``what`` naming the input (a
config key such as ``terrain.resolution``, or a file) and a message saying what was expected.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

import numpy as np

from locoplan.errors import TerrainError
from locoplan.terrain.heightmap import HeightMap

MIN_MAP_SIZE = (1.2, 0.8)
"""[m] smallest map (x, y): HyQ's 1.0 x 0.5 m footprint plus a margin."""

NOMINAL_FEET = ((0.37, 0.32), (0.37, -0.32), (-0.37, 0.32), (-0.37, -0.32))
"""[m] nominal foot positions relative to the trunk (LF, RF, LH, RH), for the start check."""

MAX_START_FEET_SPREAD = 0.12
"""[m] largest height difference between the four nominal feet at the start (our choice: the
paper's legs reach terrain height differences up to about 12 cm)."""


def key(name: str) -> str:
    return f"terrain.{name}"


def number(value: Any, what: str, *, positive: bool = False) -> float:
    """A finite float (booleans and strings rejected)."""
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise TerrainError(what, f"expected a {'positive ' if positive else ''}number, "
                           f"got {value!r}")
    if positive and value <= 0:
        raise TerrainError(what, f"expected a positive number, got {value!r}")
    return float(value)


def optional_number(value: Any, what: str) -> float | None:
    return None if value is None else number(value, what)


def count(value: Any, what: str, *, minimum: int = 1) -> int:
    if isinstance(value, bool) or not isinstance(value, int) or value < minimum:
        raise TerrainError(what, f"expected an integer >= {minimum}, got {value!r}")
    return int(value)


def xy(value: Any, what: str) -> tuple[float, float]:
    """A pair ``[x, y]`` of finite numbers [m]."""
    if isinstance(value, (str, bytes, Mapping)) or not hasattr(value, "__len__") or len(value) != 2:
        raise TerrainError(what, f"expected a pair [x, y] in metres, got {value!r}")
    return number(value[0], what), number(value[1], what)


def choice(value: Any, what: str, options: tuple[str, ...]) -> str:
    if value not in options:
        raise TerrainError(what, f"expected one of {', '.join(options)}, got {value!r}")
    return str(value)


def optional_seed(value: Any, what: str) -> int | None:
    return None if value is None else count(value, what, minimum=0)


def check_grid(z: np.ndarray, what: str) -> np.ndarray:
    """A 2-D array of finite heights [m], as float64."""
    z = np.asarray(z)
    if z.ndim != 2:
        raise TerrainError(what, f"expected a 2-D array of heights (one channel), got shape "
                           f"{z.shape}")
    if not (np.issubdtype(z.dtype, np.floating) or np.issubdtype(z.dtype, np.integer)):
        raise TerrainError(what, f"expected numeric heights, got dtype {z.dtype}")
    z = z.astype(np.float64)
    bad = ~np.isfinite(z)
    if bad.any():
        r, c = np.argwhere(bad)[0]
        raise TerrainError(what, f"expected finite heights, found {int(bad.sum())} NaN or "
                           f"infinite values (first at row {r}, column {c})")
    return z


def check_extent(shape: tuple[int, int], resolution: float, what: str) -> None:
    """The grid must be at least :data:`MIN_MAP_SIZE` in x and y."""
    ny, nx = shape
    lx, ly = (nx - 1) * resolution, (ny - 1) * resolution
    mx, my = MIN_MAP_SIZE
    if lx < mx - 1e-9 or ly < my - 1e-9:
        raise TerrainError(what, f"expected a map of at least {mx} x {my} m (the robot is "
                           f"1.0 x 0.5 m), got {lx:.3g} x {ly:.3g} m ({nx} x {ny} cells at "
                           f"{resolution} m/cell)")


def check_start_goal(hm: HeightMap) -> None:
    """Start on the map on solid, flat-enough ground; goal ahead of it on the map."""
    sx, sy = hm.start
    what = f"{key('start')} {[sx, sy]}"
    if not bool(hm.contains(sx, sy)):
        raise TerrainError(what, f"expected a start on the map x [{hm.x_min:.3f}, "
                           f"{hm.x_max:.3f}] y [{hm.y_min:.3f}, {hm.y_max:.3f}] m")
    feet = np.array(NOMINAL_FEET) + np.array([sx, sy])
    off = ~hm.contains(feet[:, 0], feet[:, 1])
    if off.any():
        raise TerrainError(what, "expected the four nominal feet at start + (+-0.37, +-0.32) m "
                           f"on the map, but {feet[off].round(3).tolist()} are off it")
    if hm.hole_below is not None:
        if bool(hm.is_hole(sx, sy)):
            raise TerrainError(what, f"expected solid ground at the start, but it is "
                               f"{float(hm.height(sx, sy)):.3f} m, below hole_below "
                               f"{hm.hole_below} m")
        holes = hm.is_hole(feet[:, 0], feet[:, 1])
        if holes.any():
            raise TerrainError(what, "expected the four nominal feet at start + (+-0.37, "
                               f"+-0.32) m on solid ground, but {feet[holes].round(3).tolist()}"
                               f" are below hole_below {hm.hole_below} m")
    hf = hm.height(feet[:, 0], feet[:, 1])
    if np.ptp(hf) > MAX_START_FEET_SPREAD:
        raise TerrainError(what, "expected ground flat enough to stand on: the four nominal feet"
                           f" differ in height by {np.ptp(hf):.3f} m (at most "
                           f"{MAX_START_FEET_SPREAD} m)")
    gwhat = f"{key('goal_x')} {hm.goal_x}"
    if not (sx < hm.goal_x <= hm.x_max + 1e-9):
        raise TerrainError(gwhat, f"expected a goal ahead of the start x {sx} and on the map "
                           f"(x <= {hm.x_max:.3f} m)")
