"""HeightMap: a regular grid of ground heights [m] with vectorized bilinear lookups.

Grid convention (used everywhere in locoplan): ``z`` has shape ``(ny, nx)`` and ``z[iy, ix]`` is
the height at ``x = x0 + ix * resolution``, ``y = y0 + iy * resolution``; row 0 is the smallest y.
The map covers ``[x0, x_max] x [y0, y_max]`` with grid nodes on both borders. Points outside the
map are clamped to the nearest border point (the ground continues flat beyond the edge).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
from numba import njit
from numpy.typing import ArrayLike, NDArray

from locoplan.errors import TerrainError

if TYPE_CHECKING:
    from locoplan.terrain.primitives import Block

FloatArray = NDArray[np.float64]


def grid_cell(shape: tuple[int, int], origin: tuple[float, float], resolution: float,
              x: ArrayLike, y: ArrayLike):
    """Lower-left node indices ``(ix, iy)`` and offsets ``(tx, ty)`` in [0, 1] of points
    ``(x, y)`` [m] clamped onto a grid of ``shape`` (ny, nx)."""
    x, y = np.broadcast_arrays(np.asarray(x, float), np.asarray(y, float))
    ny, nx = shape
    fx = np.clip((x - origin[0]) / resolution, 0.0, nx - 1)
    fy = np.clip((y - origin[1]) / resolution, 0.0, ny - 1)
    ix = np.minimum(fx.astype(np.intp), nx - 2)
    iy = np.minimum(fy.astype(np.intp), ny - 2)
    return ix, iy, fx - ix, fy - iy


def bilinear_numpy(grid: np.ndarray, origin: tuple[float, float], resolution: float,
                   x: ArrayLike, y: ArrayLike) -> FloatArray:
    """:func:`bilinear` in numpy (grid_cell's clamps, four gathers, one blend): the reference
    the compiled version is tested against, bit for bit."""
    ix, iy, tx, ty = grid_cell(grid.shape, origin, resolution, x, y)
    g00, g10 = grid[iy, ix], grid[iy, ix + 1]
    g01, g11 = grid[iy + 1, ix], grid[iy + 1, ix + 1]
    return (g00 * (1 - tx) + g10 * tx) * (1 - ty) + (g01 * (1 - tx) + g11 * tx) * ty


@njit(cache=True)
def _bilinear_points(g, x0, y0, res, xs, ys, out):
    """out[k] = the bilinear blend of g at (xs[k], ys[k]): grid_cell's clamps and
    bilinear_numpy's blend, the same operations in the same order, point by point.

    planning/kernel.py's _stencil and _blend_at are the same lines inside the objective. They are
    not shared across the two files on purpose: numba's on-disk cache checks only the source file
    of the function it caches, so a kernel inlining a helper from here would keep stale compiled
    code after an edit of this file."""
    ny, nx = g.shape
    for k in range(xs.size):
        if math.isnan(xs[k]) or math.isnan(ys[k]):
            out[k] = math.nan  # (an index from NaN would read anywhere)
            continue
        fx = min(max((xs[k] - x0) / res, 0.0), nx - 1.0)
        fy = min(max((ys[k] - y0) / res, 0.0), ny - 1.0)
        ix = min(int(fx), nx - 2)
        iy = min(int(fy), ny - 2)
        tx, ty = fx - ix, fy - iy
        out[k] = ((g[iy, ix] * (1 - tx) + g[iy, ix + 1] * tx) * (1 - ty)
                  + (g[iy + 1, ix] * (1 - tx) + g[iy + 1, ix + 1] * tx) * ty)


def bilinear(grid: np.ndarray, origin: tuple[float, float], resolution: float, x: ArrayLike,
             y: ArrayLike) -> FloatArray:
    """Bilinear interpolation of ``grid[iy, ix]`` (node ``(x0 + ix*res, y0 + iy*res)``) at points
    ``(x, y)`` [m] of any broadcastable shape; points off the grid are clamped onto it.

    Compiled (numba): the planner's initial guess asks ~100 times a replan for a few to a few
    hundred points, where the numpy version's fixed cost was 40-180 us a call, 8-35 us compiled
    (tests/test_terrain.py checks the two agree bit for bit). NaN coordinates give NaN."""
    x, y = np.broadcast_arrays(np.asarray(x, float), np.asarray(y, float))
    # writable C-ordered copies (a few hundred numbers): one compiled version whatever the
    # caller's arrays (read-only broadcast views, strided slices)
    xs, ys = np.array(x, order="C").ravel(), np.array(y, order="C").ravel()
    out = np.empty(xs.size)
    if not grid.flags.c_contiguous:  # (HeightMap.z and the cost map's total are)
        grid = np.ascontiguousarray(grid)
    _bilinear_points(grid, float(origin[0]), float(origin[1]), float(resolution), xs, ys, out)
    return out.reshape(x.shape)[()]  # a float64 scalar for scalar x, y, as numpy's


@dataclass(frozen=True, eq=False)
class HeightMap:
    """Ground heights on a regular grid, plus the scenario's start, goal and hole threshold.

    Attributes:
        z: ``(ny, nx)`` heights [m] (read-only float64 copy), ``z[iy, ix]`` at
            ``(x0 + ix*resolution, y0 + iy*resolution)``.
        resolution: grid spacing [m/cell], > 0.
        origin: ``(x0, y0)`` [m], the world position of ``z[0, 0]``.
        start: ``(x, y)`` [m] where the trunk starts.
        goal_x: [m] the trial succeeds when the trunk passes this x (walking is along +x).
        hole_below: [m] ground below this height is a gap floor (a foot touching it ends the
            trial as ``stepped_in_gap``); ``None`` when the terrain has no holes.
        name: a label for logs and pictures.
        blocks: the exact ground as solid boxes (terrain/primitives.py), whose tops the grid
            samples; None (every image map, the ramp, any derived map): the grid is the ground.
            The simulator may collide with them instead of the grid (``sim.terrain_geoms``).
        noise_std: [m] the per-cell height uncertainty (one standard deviation) the map carries,
            as an elevation map carries a variance layer, here one value for the whole map: 0 for
            an exact map; a perceived map (perturb/map.py) sets it to its noise model's sigma.
    """

    z: FloatArray
    resolution: float
    origin: tuple[float, float] = (0.0, 0.0)
    start: tuple[float, float] = (0.0, 0.0)
    goal_x: float = 0.0
    hole_below: float | None = None
    name: str = "heightmap"
    blocks: tuple[Block, ...] | None = None
    noise_std: float = 0.0

    def __post_init__(self) -> None:
        z = np.array(self.z, dtype=np.float64, copy=True, order="C")  # C: bilinear's layout
        what = f"heightmap '{self.name}'"
        if z.ndim != 2 or min(z.shape) < 2:
            raise TerrainError(what, f"expected a 2-D grid of at least 2 x 2, got shape {z.shape}")
        if not np.all(np.isfinite(z)):
            raise TerrainError(what, f"expected finite heights, found {np.sum(~np.isfinite(z))}"
                               " NaN or infinite cells")
        if not (np.isfinite(self.resolution) and self.resolution > 0):
            raise TerrainError(what, f"expected a positive resolution, got {self.resolution}")
        if not (np.isfinite(self.noise_std) and self.noise_std >= 0):
            raise TerrainError(what, f"expected a height uncertainty >= 0, got {self.noise_std}")
        z.flags.writeable = False
        object.__setattr__(self, "z", z)
        object.__setattr__(self, "resolution", float(self.resolution))
        object.__setattr__(self, "origin", (float(self.origin[0]), float(self.origin[1])))
        object.__setattr__(self, "start", (float(self.start[0]), float(self.start[1])))
        object.__setattr__(self, "goal_x", float(self.goal_x))
        object.__setattr__(self, "noise_std", float(self.noise_std))
        if self.hole_below is not None:
            object.__setattr__(self, "hole_below", float(self.hole_below))
        if self.blocks is not None:
            object.__setattr__(self, "blocks", tuple(self.blocks))

    # ----------------------------------------------------------------------------- geometry
    @property
    def shape(self) -> tuple[int, int]:
        """``(ny, nx)``: number of grid nodes along y and x."""
        return self.z.shape

    @property
    def x_min(self) -> float:
        """[m] smallest x on the map (column 0)."""
        return self.origin[0]

    @property
    def y_min(self) -> float:
        """[m] smallest y on the map (row 0)."""
        return self.origin[1]

    @property
    def x_max(self) -> float:
        """[m] largest x on the map (last column)."""
        return self.origin[0] + (self.shape[1] - 1) * self.resolution

    @property
    def y_max(self) -> float:
        """[m] largest y on the map (last row)."""
        return self.origin[1] + (self.shape[0] - 1) * self.resolution

    @property
    def size(self) -> tuple[float, float]:
        """``(length along x, width along y)`` [m]."""
        return self.x_max - self.x_min, self.y_max - self.y_min

    def xs(self) -> FloatArray:
        """x of every column [m], shape ``(nx,)``."""
        return np.asarray(self.origin[0] + np.arange(self.shape[1]) * self.resolution, np.float64)

    def ys(self) -> FloatArray:
        """y of every row [m], shape ``(ny,)``."""
        return np.asarray(self.origin[1] + np.arange(self.shape[0]) * self.resolution, np.float64)

    def contains(self, x: ArrayLike, y: ArrayLike) -> NDArray[np.bool_]:
        """True where ``(x, y)`` [m] lies on the map (borders included)."""
        x, y = np.asarray(x, float), np.asarray(y, float)
        eps = 1e-9
        return ((x >= self.x_min - eps) & (x <= self.x_max + eps)
                & (y >= self.y_min - eps) & (y <= self.y_max + eps))

    def dilated(self, radius: float) -> HeightMap:
        """This map with every node raised to the highest node within ``radius`` [m] (rounded
        to whole cells; a disk): the ground a sphere of that radius meets, for swing paths
        (planning/horizon.py swing_shape). Built once per radius."""
        cache = self.__dict__.setdefault("_dilated", {})
        n = round(radius / self.resolution)
        if n not in cache:
            if n <= 0:
                cache[n] = self
            else:
                import cv2

                disk = cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (2 * n + 1, 2 * n + 1))
                z = np.asarray(cv2.dilate(np.ascontiguousarray(self.z), disk,
                                          borderType=cv2.BORDER_REPLICATE), dtype=np.float64)
                cache[n] = HeightMap(z, self.resolution, self.origin, self.start, self.goal_x,
                                     self.hole_below, f"{self.name} dilated {n}",
                                     noise_std=self.noise_std)
        return cache[n]

    # ----------------------------------------------------------------------------- lookups
    def _cell(self, x: ArrayLike, y: ArrayLike):
        return grid_cell(self.shape, self.origin, self.resolution, x, y)

    def height(self, x: ArrayLike, y: ArrayLike) -> FloatArray:
        """Bilinearly interpolated ground height [m] at ``(x, y)`` [m].

        ``x`` and ``y`` broadcast together (any shape, e.g. a CMA-ES population ``(pop, k)``);
        the result has their broadcast shape. Points off the map take the nearest border value.
        """
        return bilinear(self.z, self.origin, self.resolution, x, y)

    def gradient(self, x: ArrayLike, y: ArrayLike) -> tuple[FloatArray, FloatArray]:
        """``(dz/dx, dz/dy)`` [-] of the bilinear surface at ``(x, y)`` [m] (clamped like
        height)."""
        ix, iy, tx, ty = self._cell(x, y)
        z, r = self.z, self.resolution
        z00, z10 = z[iy, ix], z[iy, ix + 1]
        z01, z11 = z[iy + 1, ix], z[iy + 1, ix + 1]
        gx = ((z10 - z00) * (1 - ty) + (z11 - z01) * ty) / r
        gy = ((z01 - z00) * (1 - tx) + (z11 - z10) * tx) / r
        return gx, gy

    def normal(self, x: ArrayLike, y: ArrayLike) -> FloatArray:
        """Unit upward surface normal at ``(x, y)`` [m]; shape ``broadcast(x, y).shape + (3,)``.

        Off the map it is the normal at the nearest border point.
        """
        gx, gy = self.gradient(x, y)
        n = np.stack([-gx, -gy, np.ones_like(gx)], axis=-1)
        return n / np.linalg.norm(n, axis=-1, keepdims=True)

    def is_hole(self, x: ArrayLike, y: ArrayLike) -> NDArray[np.bool_]:
        """True where the ground height at ``(x, y)`` [m] is below ``hole_below`` (a gap floor).

        All False when the terrain has no holes (``hole_below is None``).
        """
        h = self.height(x, y)
        if self.hole_below is None:
            return np.zeros(h.shape, dtype=bool)
        return h < self.hole_below

    def __repr__(self) -> str:
        ny, nx = self.shape
        return (f"HeightMap(name={self.name!r}, {nx}x{ny} nodes at {self.resolution} m, "
                f"x [{self.x_min:.3f}, {self.x_max:.3f}] y [{self.y_min:.3f}, {self.y_max:.3f}] m, "
                f"z [{self.z.min():.3f}, {self.z.max():.3f}] m, start={self.start}, "
                f"goal_x={self.goal_x}, hole_below={self.hole_below})")
