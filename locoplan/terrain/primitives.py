"""The ground as exact solids: vertical blocks whose tops are the terrain's flat parts.

A generator that builds its ground from boxes (stones, platforms) or from a piecewise constant
x-profile (flat, gap, stairs, pallet) also returns those boxes as :class:`Block` s on its
HeightMap (``HeightMap.blocks``); :func:`locoplan.terrain.scene.add_terrain` can then give MuJoCo
the blocks as box geoms (``sim.terrain_geoms``) instead of the hfield, whose cells interpolate a
slope across every vertical edge. The planner's HeightMap and CostMap stay the grid.

A block is a solid prism standing on the scene's base: its footprint is a ``length x width``
rectangle [m] centred at ``(x, y)`` and turned by ``yaw`` [rad] about +z, its top is at ``top``
[m]; its bottom is the scene's (add_terrain puts every block's bottom at the base slab's). The
ground height at a point is the highest top of the blocks whose footprint holds it, exactly as
the generators raise their grids (``stones._box``: ``z = max(z, top)`` inside the footprint).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from locoplan.terrain.heightmap import FloatArray

SAMPLES_PER_CELL = 4
"""Profile samples per map cell when looking for a profile's runs (our choice): a run must span
at least two samples (half a cell) to count as a flat part; a narrower one, or a slope, and the
profile gets no blocks (its terrain keeps the hfield)."""


@dataclass(frozen=True)
class Block:
    """A solid vertical box: footprint centre ``(x, y)`` [m], ``length`` along its own x and
    ``width`` along its own y [m] (both > 0), turned by ``yaw`` [rad] about +z, top at ``top``
    [m]. Its bottom is the scene's base."""

    x: float
    y: float
    length: float
    width: float
    yaw: float
    top: float

    def contains(self, x: ArrayLike, y: ArrayLike) -> np.ndarray:
        """True where ``(x, y)`` [m] lies in the footprint (borders included)."""
        dx, dy = np.asarray(x, float) - self.x, np.asarray(y, float) - self.y
        c, s = np.cos(self.yaw), np.sin(self.yaw)
        u, w = c * dx + s * dy, -s * dx + c * dy
        return (np.abs(u) <= self.length / 2) & (np.abs(w) <= self.width / 2)


def rect(x0: float, x1: float, y0: float, y1: float, top: float) -> Block:
    """The unturned block over ``[x0, x1] x [y0, y1]`` [m] with its top at ``top`` [m]."""
    return Block(x=(x0 + x1) / 2, y=(y0 + y1) / 2, length=x1 - x0, width=y1 - y0, yaw=0.0,
                 top=float(top))


def profile_blocks(profile: Callable[[FloatArray], FloatArray], xs: FloatArray, ys: FloatArray,
                   ) -> tuple[Block, ...] | None:
    """The blocks of a ground whose height is ``profile(x)``, on the map ``xs`` x ``ys`` [m]
    (node coordinates): one block per run of constant height, spanning the map in y, its x edges
    where the profile changes value (found by bisecting the profile itself down to adjacent
    floats: a grid node not exactly on an edge lies in the block of its own height).

    None when the profile is not piecewise constant at :data:`SAMPLES_PER_CELL` samples per cell
    (a run narrower than two samples, e.g. a ramp's slope, or a value between two runs' found
    while bisecting).
    """
    x_min, x_max = float(xs[0]), float(xs[-1])
    n = SAMPLES_PER_CELL * (xs.size - 1)
    xf = np.linspace(x_min, x_max, n + 1)
    v = np.asarray(profile(xf), dtype=np.float64)
    change = np.flatnonzero(v[1:] != v[:-1])  # a change between xf[i] and xf[i + 1]
    if change.size and np.diff(change).min(initial=2) < 2:
        return None  # a run of one sample: a slope, not a step
    lo, hi = xf[change].copy(), xf[change + 1].copy()
    v_lo, v_hi = v[change], v[change + 1]
    for _ in range(200):  # bisect every change at once down to adjacent floats
        mid = lo + (hi - lo) / 2
        open_ = (mid > lo) & (mid < hi)
        if not open_.any():
            break
        vm = np.asarray(profile(mid), dtype=np.float64)
        if np.any(open_ & (vm != v_lo) & (vm != v_hi)):
            return None  # a third value inside a change: not a single step
        left = open_ & (vm == v_lo)
        lo = np.where(left, mid, lo)
        hi = np.where(open_ & ~left, mid, hi)
    edges = [x_min, *hi.tolist(), x_max]  # hi: the first float with the next run's value
    tops = [float(v[0]), *v_hi.tolist()]
    y0, y1 = float(ys[0]), float(ys[-1])
    return tuple(rect(a, b, y0, y1, t) for a, b, t in zip(edges[:-1], edges[1:], tops,
                                                            strict=True))
