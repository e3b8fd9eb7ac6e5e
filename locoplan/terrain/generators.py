"""Terrain generators whose ground varies along x only: flat, gap, stairs, pallet, ramp, step,
hurdle.

Each takes the terrain config (a plain mapping of the keys in ``configs/terrain/<name>.yaml``)
and the trial's random generator, and returns an unvalidated :class:`HeightMap`. World frame:
the robot walks along +x; the start ground is at z = 0; features sit at fixed x (config keys),
so overriding ``terrain.start`` gives a longer or shorter run-up. A ``goal_x`` of null means
"0.8 m onto the last flat part" (computed). The map runs from 1 m behind the start to 1 m past
the goal (or the last feature) and spans ``width`` in y, centred on y = 0.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from typing import Any

import numpy as np

from locoplan.errors import TerrainError
from locoplan.terrain import validate as v
from locoplan.terrain.heightmap import FloatArray, HeightMap
from locoplan.terrain.primitives import profile_blocks

MARGIN = 1.0
"""[m] map extent behind the start and past the goal (our choice)."""

GOAL_PAST_FEATURE = 0.8
"""[m] default goal distance onto the last flat part, past the last feature (our choice)."""


def get(cfg: Mapping[str, Any], name: str) -> Any:
    """``cfg[name]``, or a TerrainError naming the missing key."""
    if name not in cfg:
        raise TerrainError(v.key(name), f"missing from the '{cfg.get('name')}' terrain config")
    return cfg[name]


def common(cfg: Mapping[str, Any]) -> dict[str, Any]:
    """The keys every terrain has: resolution, start, goal_x, hole_below (and width)."""
    return {
        "resolution": v.number(get(cfg, "resolution"), v.key("resolution"), positive=True),
        "start": v.xy(get(cfg, "start"), v.key("start")),
        "goal_x": v.optional_number(get(cfg, "goal_x"), v.key("goal_x")),
        "hole_below": v.optional_number(get(cfg, "hole_below"), v.key("hole_below")),
        "width": v.number(cfg.get("width", 2.0), v.key("width"), positive=True),
    }


def grid(x_min: float, x_max: float, y_min: float, y_max: float, res: float,
         ) -> tuple[FloatArray, FloatArray]:
    """Node coordinates ``(xs, ys)`` [m] covering the box, starting exactly at its min corner."""
    nx = int(np.ceil((x_max - x_min) / res - 1e-9)) + 1
    ny = int(np.ceil((y_max - y_min) / res - 1e-9)) + 1
    if nx * ny > 25_000_000:
        raise TerrainError(v.key("resolution"), f"expected a map of at most 25 million cells, got "
                           f"{nx} x {ny} at {res} m/cell")
    return (np.asarray(x_min + np.arange(nx) * res, np.float64),
            np.asarray(y_min + np.arange(ny) * res, np.float64))


def profile_map(cfg: Mapping[str, Any], profile: Callable[[FloatArray], FloatArray],
                feature_end: float) -> HeightMap:
    """A HeightMap whose height depends on x only: ``z[iy, ix] = profile(xs)[ix]``; with the
    profile's runs as blocks when it is piecewise constant (primitives.profile_blocks).

    Args:
        profile: heights [m] for an array of x [m].
        feature_end: [m] x where the last feature ends (the default goal is 0.8 m past it).
    """
    c = common(cfg)
    sx = c["start"][0]
    goal = c["goal_x"] if c["goal_x"] is not None else round(feature_end + GOAL_PAST_FEATURE, 9)
    x_end = max(goal, feature_end) + MARGIN
    xs, ys = grid(sx - MARGIN, x_end, -c["width"] / 2, c["width"] / 2, c["resolution"])
    z = np.broadcast_to(profile(xs), (ys.size, xs.size))
    return HeightMap(z=z, resolution=c["resolution"], origin=(xs[0], ys[0]), start=c["start"],
                     goal_x=goal, hole_below=c["hole_below"], name=str(cfg["name"]),
                     blocks=profile_blocks(profile, xs, ys))  # None for a ramp


def flat(cfg: Mapping[str, Any], rng: np.random.Generator) -> HeightMap:
    """Flat ground at z = 0."""
    return profile_map(cfg, np.zeros_like, feature_end=common(cfg)["start"][0])


def gap(cfg: Mapping[str, Any], rng: np.random.Generator) -> HeightMap:
    """Flat ground, a gap of ``gap_width`` starting at ``gap_x``, then ground at ``far_side``."""
    x0 = v.number(get(cfg, "gap_x"), v.key("gap_x"))
    w = v.number(get(cfg, "gap_width"), v.key("gap_width"), positive=True)
    depth = v.number(get(cfg, "depth"), v.key("depth"), positive=True)
    far = v.number(get(cfg, "far_side"), v.key("far_side"))
    hole = common(cfg)["hole_below"]
    if hole is None or not (-depth < hole < min(0.0, far)):
        raise TerrainError(f"{v.key('hole_below')} {hole}", f"expected a height between the gap "
                           f"floor {-depth} m and the lower side {min(0.0, far)} m")
    eps = 1e-9

    def profile(x: FloatArray) -> FloatArray:
        return np.where(x < x0 - eps, 0.0, np.where(x < x0 + w - eps, -depth, far))

    return profile_map(cfg, profile, feature_end=x0 + w)


def _staircase(x: FloatArray, x0: float, rise: float, tread: float, n: int) -> FloatArray:
    """Sum of ``n`` risers of ``rise`` [m] at x0, x0 + tread, ... (negative rise: down)."""
    k = np.clip(np.floor((x - x0) / tread + 1e-9) + 1, 0, n)
    return rise * k


def _block(x: FloatArray, x0: float, x1: float, h: float) -> FloatArray:
    """``h`` [m] on ``[x0, x1)``, 0 elsewhere (edges to 1e-9 m, as :func:`_staircase`)."""
    return np.where((x >= x0 - 1e-9) & (x < x1 - 1e-9), h, 0.0)


def stairs(cfg: Mapping[str, Any], rng: np.random.Generator) -> HeightMap:
    """``count`` steps of ``rise`` x ``tread`` from ``first_step``: up, down, or up then down."""
    x0 = v.number(get(cfg, "first_step"), v.key("first_step"))
    rise = v.number(get(cfg, "rise"), v.key("rise"), positive=True)
    tread = v.number(get(cfg, "tread"), v.key("tread"), positive=True)
    n = v.count(get(cfg, "count"), v.key("count"))
    direction = v.choice(get(cfg, "direction"), v.key("direction"), ("up", "down", "up_down"))
    landing = v.number(get(cfg, "landing"), v.key("landing"), positive=True)
    last = x0 + (n - 1) * tread  # last riser of the first flight
    if direction == "up_down":
        x1 = last + landing  # first riser of the way down

        def profile(x: FloatArray) -> FloatArray:
            return _staircase(x, x0, rise, tread, n) + _staircase(x, x1, -rise, tread, n)

        return profile_map(cfg, profile, feature_end=x1 + (n - 1) * tread)
    sign = 1.0 if direction == "up" else -1.0
    return profile_map(cfg, lambda x: _staircase(x, x0, sign * rise, tread, n), feature_end=last)


def pallet(cfg: Mapping[str, Any], rng: np.random.Generator) -> HeightMap:
    """A climb onto a pallet stack: ``steps`` steps of ``step_height`` x ``step_depth``."""
    x0 = v.number(get(cfg, "first_step"), v.key("first_step"))
    h = v.number(get(cfg, "step_height"), v.key("step_height"), positive=True)
    d = v.number(get(cfg, "step_depth"), v.key("step_depth"), positive=True)
    n = v.count(get(cfg, "steps"), v.key("steps"))
    return profile_map(cfg, lambda x: _staircase(x, x0, h, d, n), feature_end=x0 + (n - 1) * d)


def ramp(cfg: Mapping[str, Any], rng: np.random.Generator) -> HeightMap:
    """A ramp of ``angle`` [rad] and horizontal ``length`` from ``ramp_x``, up or down."""
    x0 = v.number(get(cfg, "ramp_x"), v.key("ramp_x"))
    angle = v.number(get(cfg, "angle"), v.key("angle"))
    if not 0 < angle < 1.2:
        raise TerrainError(f"{v.key('angle')} {angle}", "expected an angle in (0, 1.2) rad")
    length = v.number(get(cfg, "length"), v.key("length"), positive=True)
    direction = v.choice(get(cfg, "direction"), v.key("direction"), ("up", "down"))
    slope = np.tan(angle) * (1.0 if direction == "up" else -1.0)
    return profile_map(cfg, lambda x: slope * np.clip(x - x0, 0.0, length),
                       feature_end=x0 + length)


def step(cfg: Mapping[str, Any], rng: np.random.Generator) -> HeightMap:
    """One step of ``height`` at ``step_x``: up, down, or up onto a block ``length`` long and
    down again (issue 15's 10 to 35 cm steps)."""
    x0 = v.number(get(cfg, "step_x"), v.key("step_x"))
    h = v.number(get(cfg, "height"), v.key("height"), positive=True)
    direction = v.choice(get(cfg, "direction"), v.key("direction"), ("up", "down", "up_down"))
    length = v.number(get(cfg, "length"), v.key("length"), positive=True)
    if direction == "up_down":
        return profile_map(cfg, lambda x: _block(x, x0, x0 + length, h),
                           feature_end=x0 + length)
    sign = 1.0 if direction == "up" else -1.0
    return profile_map(cfg, lambda x: _block(x, x0, np.inf, sign * h), feature_end=x0)


def hurdle(cfg: Mapping[str, Any], rng: np.random.Generator) -> HeightMap:
    """Flat ground with a bar of ``height`` and ``thickness`` (along x) across the path at
    ``hurdle_x``: the legs must step over it, the trunk pass above it."""
    x0 = v.number(get(cfg, "hurdle_x"), v.key("hurdle_x"))
    h = v.number(get(cfg, "height"), v.key("height"), positive=True)
    t = v.number(get(cfg, "thickness"), v.key("thickness"), positive=True)
    res = common(cfg)["resolution"]
    if t < res - 1e-9:
        raise TerrainError(f"{v.key('thickness')} {t}", f"expected a bar at least one map cell "
                           f"({res} m) thick, so that the map holds its top")
    return profile_map(cfg, lambda x: _block(x, x0, x0 + t, h), feature_end=x0 + t)
