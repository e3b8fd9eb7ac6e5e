"""The map the planner sees is not the world (issue 13, ``errors.map``).

A :class:`PerceivedMap` builds the height map the planner, its cost map and the executor's swing
read from the true one (what MuJoCo simulates and the outcome monitor scores, never changed)
plus seeded error models:

- ``noise_std`` [m]: per-cell Gaussian height noise, drawn afresh for the cells a rebuild sees
  (each rebuild is a new scan); with ``rebuild_every: 0`` it is drawn once per trial.
- rigid offset: the whole map shifted by (``offset_x``, ``offset_y``) [m] plus ``offset_xy`` [m]
  in a direction drawn from the seed, raised by ``offset_z`` [m] and turned by ``offset_yaw``
  [rad] about the terrain's start (a localization error: a feature at true q appears at
  R(yaw) (q - start) + start + (dx, dy)). The true grid is resampled under the transform
  (``cv2.warpAffine``, bilinear; beyond the map the border continues, as HeightMap does).
- drift: the same transform growing with the distance walked (the CoM's horizontal path length,
  sampled at the replans): ``drift_x``/``drift_y``/``drift_z`` [m per m], ``drift_xy`` [m per m]
  in a seeded direction, ``drift_yaw`` [rad per m]. It enters the map at its rebuilds.
- missing cells: square patches of side ``missing_patch`` [m] at seeded places (fixed for the
  trial) until ``missing_fraction`` of the cells has no data; they are filled from their
  neighbours by OpenCV inpainting (Navier-Stokes: the installed OpenCV's Telea is off by up to
  1.4 units on float images, opencv/opencv#25404, i.e. 1.4 m on a map in metres).
- rebuilds: the map is rebuilt at every ``rebuild_every``-th replan (0: never, the map of the
  start is kept), seeing only the cells within ``range`` [m] of the CoM (null: all). Cells out
  of range keep what was last seen; cells never seen read flat, at the height the first build
  saw under the robot (our choice: an optimistic robot, as a map initialised to the ground).

With every model off the perceived map *is* the true one (same objects, no random draw), so a
trial with ``errors=none`` gives exactly the numbers it gave before issue 13. The generator is
derived from the trial seed alone (``[seed, 13, MAP_STREAM]``), one child stream per model, so
a model's draws do not depend on the other models' settings (common random numbers across a
sweep).
"""

from __future__ import annotations

import math
import time
from collections.abc import Mapping
from dataclasses import dataclass, fields
from pathlib import Path
from typing import Any

import cv2
import numpy as np
from numpy.typing import NDArray

from locoplan import plots
from locoplan.errors import ConfigError
from locoplan.terrain.costmap import CostMap
from locoplan.terrain.heightmap import HeightMap

MAP_STREAM = 0x6D6170  # "map": the map errors' seed stream, beside the trial's own draws
EVAL_RADIUS = 0.5  # [m] map_error_* are measured within this distance of the CoM (our choice)
INPAINT_RADIUS = 3  # [cells] neighbourhood of the inpainting (our choice)
MAX_MISSING = 0.9  # a larger missing fraction leaves too little to fill from


@dataclass(frozen=True)
class MapErrors:
    """The ``errors.map`` block, validated; every field's off value is its default."""

    noise_std: float = 0.0  # [m]
    offset_x: float = 0.0  # [m]
    offset_y: float = 0.0  # [m]
    offset_z: float = 0.0  # [m]
    offset_yaw: float = 0.0  # [rad]
    offset_xy: float = 0.0  # [m] length, seeded direction
    drift_x: float = 0.0  # [m/m]
    drift_y: float = 0.0  # [m/m]
    drift_z: float = 0.0  # [m/m]
    drift_yaw: float = 0.0  # [rad/m]
    drift_xy: float = 0.0  # [m/m] length, seeded direction
    missing_fraction: float = 0.0  # [-]
    missing_patch: float = 0.1  # [m]
    rebuild_every: int = 1  # [phases]
    range: float | None = None  # [m]

    NONNEGATIVE = ("noise_std", "offset_xy", "drift_xy", "missing_fraction")

    @classmethod
    def from_config(cls, block: Any) -> MapErrors:
        """Validate a ``map:`` block (a mapping; missing keys are off, unknown keys an error)."""
        if block is None:
            return cls()
        if hasattr(block, "items") and not isinstance(block, Mapping):  # DictConfig
            from omegaconf import OmegaConf

            block = OmegaConf.to_container(block, resolve=True)
        if not isinstance(block, Mapping):
            raise ConfigError("errors.map", f"expected a mapping of error models, got {block!r}")
        names = [f.name for f in fields(cls)]
        unknown = sorted(set(map(str, block)) - set(names))
        if unknown:
            raise ConfigError(f"errors.map.{unknown[0]}",
                              f"unknown map error model; known: {', '.join(names)}")
        vals: dict[str, Any] = {}
        for name in names:
            if name not in block:
                continue
            v, what = block[name], f"errors.map.{name}"
            if name == "range" and v is None:
                vals[name] = None
                continue
            if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
                raise ConfigError(what, f"expected a finite number, got {v!r}")
            if name == "rebuild_every":
                if not float(v).is_integer() or v < 0:
                    raise ConfigError(what, f"expected a whole number of phases >= 0, got {v!r}")
                vals[name] = int(v)
                continue
            if name in cls.NONNEGATIVE and v < 0:
                raise ConfigError(what, f"expected a number >= 0, got {v!r}")
            if name == "missing_fraction" and v > MAX_MISSING:
                raise ConfigError(what, f"expected a fraction in [0, {MAX_MISSING}], got {v!r}")
            if name in ("missing_patch", "range") and v <= 0:
                raise ConfigError(what, f"expected a length > 0 [m] (range: or null), got {v!r}")
            vals[name] = float(v)
        return cls(**vals)

    @property
    def offsets(self) -> bool:
        return any(getattr(self, k) != 0 for k in
                   ("offset_x", "offset_y", "offset_z", "offset_yaw", "offset_xy"))

    @property
    def drifts(self) -> bool:
        return any(getattr(self, k) != 0 for k in
                   ("drift_x", "drift_y", "drift_z", "drift_yaw", "drift_xy"))

    @property
    def active(self) -> bool:
        """Whether the perceived map can differ from the true one."""
        return (self.noise_std > 0 or self.offsets or self.drifts or self.missing_fraction > 0
                or self.range is not None)

    @property
    def changing(self) -> bool:
        """Whether a rebuild can change the map (else it is built once, at the start)."""
        return self.rebuild_every > 0 and (self.noise_std > 0 or self.drifts
                                           or self.range is not None)


def map_errors(cfg) -> MapErrors:
    """The trial config's ``errors.map`` (off when the config has no ``errors`` group)."""
    errors = cfg.get("errors") if hasattr(cfg, "get") else None
    block = errors.get("map") if errors is not None and hasattr(errors, "get") else None
    return MapErrors.from_config(block)


def warp(z: NDArray, resolution: float, origin: tuple[float, float], pivot: tuple[float, float],
         dx: float, dy: float, dyaw: float) -> NDArray:
    """z resampled so that the ground at true q appears at R(dyaw) (q - pivot) + pivot + (dx, dy)
    [m, rad]; bilinear, the border continues beyond the grid."""
    if dx == 0 and dy == 0 and dyaw == 0:
        return np.array(z, dtype=np.float64)
    # grid coordinates (column, row) are world (x, y) scaled: the same rotation applies
    px, py = (pivot[0] - origin[0]) / resolution, (pivot[1] - origin[1]) / resolution
    c, s = math.cos(dyaw), math.sin(dyaw)
    # destination -> source: q = R^T (p - pivot - d) + pivot
    tx, ty = px + dx / resolution, py + dy / resolution
    m = np.array([[c, s, px - (c * tx + s * ty)],
                  [-s, c, py - (-s * tx + c * ty)]])
    ny, nx = z.shape
    return cv2.warpAffine(np.asarray(z, np.float64), m, (nx, ny),
                          flags=cv2.INTER_LINEAR | cv2.WARP_INVERSE_MAP,
                          borderMode=cv2.BORDER_REPLICATE)


def missing_mask(shape: tuple[int, int], resolution: float, fraction: float, patch: float,
                 rng: np.random.Generator) -> NDArray[np.bool_]:
    """Square patches of side ``patch`` [m] (at least a cell) at uniform random places, added
    until at least ``fraction`` of the cells is covered."""
    mask = np.zeros(shape, dtype=bool)
    if fraction <= 0:
        return mask
    ny, nx = shape
    k = max(1, round(patch / resolution))
    need = fraction * mask.size
    while mask.sum() < need:
        iy = int(rng.integers(-(k - 1), ny))
        ix = int(rng.integers(-(k - 1), nx))
        mask[max(iy, 0):iy + k, max(ix, 0):ix + k] = True
    return mask


def inpaint(z: NDArray, mask: NDArray[np.bool_]) -> NDArray:
    """z with the cells of mask filled from their neighbours (cv2.inpaint, Navier-Stokes)."""
    if not mask.any():
        return z
    ref = float(np.mean(z[~mask]))  # float32 keeps ~1e-7 m relative to the centred heights
    filled = cv2.inpaint((z - ref).astype(np.float32), mask.astype(np.uint8), INPAINT_RADIUS,
                         cv2.INPAINT_NS)
    out = np.array(z, dtype=np.float64)
    out[mask] = filled[mask].astype(np.float64) + ref
    return out


class PerceivedMap:
    """The planner's HeightMap and CostMap, built from the true map and ``errors.map``.

    ``heightmap`` and ``costmap`` are the current perceived maps (the true ones when every model
    is off); :meth:`observe` is called at every replan and rebuilds them when due. ``true`` and
    ``true_costmap`` stay the truth.
    """

    def __init__(self, true_map: HeightMap, true_costmap: CostMap, errors: MapErrors,
                 costmap_cfg, foot_radius: float, seed: int) -> None:
        self.true = true_map
        self.true_costmap = true_costmap
        self.errors = errors
        self.costmap_cfg = costmap_cfg
        self.foot_radius = float(foot_radius)
        self.heightmap, self.costmap = true_map, true_costmap
        self.rebuilds = 0
        self.distance = 0.0  # [m] horizontal path length of the CoM at the replans
        self._last_xy = np.asarray(true_map.start, float)
        self._replans = 0
        self._err_sq: list[float] = []  # per replan: mean squared error near the CoM [m^2]
        self._err_max = 0.0
        self._build_ms: list[float] = []  # wall time of each rebuild (map and cost map) [ms]
        if not errors.active:
            return
        e = errors
        streams = np.random.SeedSequence([int(seed), 13, MAP_STREAM]).spawn(3)
        directions, patches, self._noise = (np.random.default_rng(s) for s in streams)
        a, b = directions.uniform(-math.pi, math.pi, 2)
        self._offset = np.array([e.offset_x + e.offset_xy * math.cos(a),
                                 e.offset_y + e.offset_xy * math.sin(a), e.offset_z, e.offset_yaw])
        self._drift = np.array([e.drift_x + e.drift_xy * math.cos(b),
                                e.drift_y + e.drift_xy * math.sin(b), e.drift_z, e.drift_yaw])
        self.missing = missing_mask(true_map.shape, true_map.resolution, e.missing_fraction,
                                    e.missing_patch, patches)
        self._seen = np.zeros(true_map.shape, dtype=bool)
        self._buffer = np.zeros(true_map.shape)
        self._unseen_height: float | None = None
        self._build(self._last_xy)

    @property
    def active(self) -> bool:
        return self.errors.active

    def transform(self) -> NDArray:
        """The current (dx [m], dy [m], dz [m], dyaw [rad]) of the map against the truth."""
        if not self.active:
            return np.zeros(4)
        return self._offset + self._drift * self.distance

    def _build(self, xy: NDArray) -> None:
        e, hm = self.errors, self.true
        dx, dy, dz, dyaw = self.transform()
        z = warp(hm.z, hm.resolution, hm.origin, hm.start, dx, dy, dyaw) + dz
        if e.noise_std > 0:
            z += e.noise_std * self._noise.standard_normal(z.shape)
        seen = np.ones(hm.shape, dtype=bool) if e.range is None else self._near(xy, e.range)
        if self._unseen_height is None:
            self._unseen_height = float(HeightMap(z, hm.resolution, hm.origin).height(*xy))
        self._buffer[seen] = z[seen]
        self._seen |= seen
        out = np.where(self._seen, self._buffer, self._unseen_height)
        out = inpaint(out, self.missing)
        self.heightmap = HeightMap(z=out, resolution=hm.resolution, origin=hm.origin,
                                   start=hm.start, goal_x=hm.goal_x, hole_below=hm.hole_below,
                                   name=f"{hm.name} (perceived)", noise_std=e.noise_std)
        self.costmap = CostMap(self.heightmap, self.costmap_cfg, self.foot_radius)

    def observe(self, com_xy: NDArray) -> bool:
        """A replan from CoM ``com_xy`` [m]: add the distance walked, rebuild the map when due
        (every ``rebuild_every``-th replan, the first included), measure its error near the
        CoM. Returns True when the maps were rebuilt (hand them to the planner and executor)."""
        xy = np.asarray(com_xy, float)[:2]
        self.distance += float(np.hypot(*(xy - self._last_xy)))
        self._last_xy = xy.copy()
        k, i = self.errors.rebuild_every, self._replans
        self._replans += 1
        rebuilt = False
        if self.active and self.errors.changing and i % k == 0:
            t0 = time.perf_counter()
            self._build(xy)
            self._build_ms.append((time.perf_counter() - t0) * 1e3)
            self.rebuilds += 1
            rebuilt = True
        self._measure(xy)
        return rebuilt

    def _near(self, xy: NDArray, radius: float) -> NDArray[np.bool_]:
        """Grid nodes within radius [m] of xy."""
        hm = self.true
        dx, dy = hm.xs() - xy[0], hm.ys() - xy[1]
        return dy[:, None] ** 2 + dx[None, :] ** 2 <= radius * radius

    def _measure(self, xy: NDArray) -> None:
        if not self.active:
            self._err_sq.append(0.0)
            return
        d = (self.heightmap.z - self.true.z)[self._near(xy, EVAL_RADIUS)]
        if d.size:
            self._err_sq.append(float(np.mean(d * d)))
            self._err_max = max(self._err_max, float(np.max(np.abs(d))))

    def summary(self) -> dict:
        """trial.json fields: the rebuilds (and their median wall time), the error the planner saw
        near the CoM (RMS over the replans of the perceived-minus-true heights within EVAL_RADIUS,
        and their largest magnitude) and the map's final transform against the truth."""
        dx, dy, dz, dyaw = (float(v) for v in self.transform())
        return {
            "map_rebuilds": self.rebuilds,
            "map_error_rms_m": float(np.sqrt(np.mean(self._err_sq))) if self._err_sq else 0.0,
            "map_error_max_m": self._err_max,
            "map_rebuild_ms_p50": float(np.median(self._build_ms)) if self._build_ms else 0.0,
            "map_offset_x_m": dx,
            "map_offset_y_m": dy,
            "map_offset_z_m": dz,
            "map_offset_yaw_rad": dyaw,
        }

    def differs(self) -> bool:
        """Whether the current perceived map differs from the true one."""
        return self.heightmap is not self.true and not np.array_equal(self.heightmap.z,
                                                                      self.true.z)


def write_map_picture(path: str | Path, true_map: HeightMap, seen: HeightMap,
                      com_path: NDArray | None = None, *, dpi: int = plots.MAP_DPI) -> Path:
    """map_seen.png: the true map, the map the planner saw last and their difference (seen -
    true), stacked, with the CoM path; the heights on one colour scale (drawn by
    locoplan/plots.py)."""
    ext = (true_map.x_min, true_map.x_max, true_map.y_min, true_map.y_max)
    lo = float(min(true_map.z.min(), seen.z.min()))
    hi = float(max(true_map.z.max(), seen.z.max()))
    diff = seen.z - true_map.z
    lim = max(float(np.abs(diff).max()), 1e-6)
    heights = {"cmap": "terrain", "vmin": lo, "vmax": hi}
    panels = (plots.Grid(true_map.z, ext, "true map (the simulator's)", "height [m]", heights),
              plots.Grid(seen.z, ext, "map the planner saw last", "height [m]", heights),
              plots.Grid(diff, ext, "seen - true", "[m]",
                         {"cmap": "RdBu_r", "vmin": -lim, "vmax": lim}))
    return plots.save_png(plots.map_error_figure(panels, com_path), path, dpi=dpi)
