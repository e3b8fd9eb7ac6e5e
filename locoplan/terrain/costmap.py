"""The terrain cost map of paper.md section 5, computed with OpenCV filters.

Features per grid cell, each mapped onto [0, 1] by :func:`log_barrier` and combined with the
config weights into ``total = sum(w_f * T_f) / sum(w_f)`` (0 safest, 1 worst):

- ``height_deviation`` [m]: RMS deviation of the heights in a square window (side ``window``
  [m]: the nodes within +-window/2 of the cell, :func:`window_cells`, so the same ground at any
  resolution) from the window mean. The authors used the mean absolute
  deviation; the RMS is its O(1)-per-cell analogue (two box filters), equal for a two-level step
  at the edge and never smaller. It is 0 exactly where the window holds one level.
- ``slope`` [rad]: angle of the surface normal from vertical, from 3x3 Sobel gradients.
- ``curvature`` [1/m]: convexity, ``max(0, -laplacian(z))`` at the window's scale,
  ``laplacian ~= 6 (mean - z) / (a (a + 1) res^2)`` for a window of 2a + 1 cells (exact for
  quadratic ground). Bowls (concave ground) cost nothing; step edges, ridges and crack rims do.
- holes: cells below the HeightMap's ``hole_below`` cost 1 whatever the features say.
- footprint (ours): a foot is a sphere, not a point. Where the ground drops by more than
  ``footprint.edge_step`` next to a node, that node is an edge; a foot centred closer than its
  radius plus ``footprint.tolerance`` (the landing error) to an edge overhangs it, and MuJoCo's
  contact with the edge face pushes it off (a foot 1 cm from a gap's rim creeps into the gap).
  Those cells cost at least 0.8 (above the planner's threshold), rising linearly to 1 on the rim.
  The window features alone grade such a cell only ~0.67: one saturated feature in a weighted
  mean of three.

Borders replicate the edge cells. The planner's extra quadratic penalty above 0.8 is not applied
here: :meth:`CostMap.cost` returns the raw cost.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

import cv2
import numpy as np
from numpy.typing import ArrayLike, NDArray

from locoplan.errors import ConfigError
from locoplan.terrain.heightmap import FloatArray, HeightMap, bilinear

FEATURES = ("height_deviation", "slope", "curvature")
_U_SATURATE = 1.0 - math.exp(-1.0)  # -ln(1 - u) reaches 1 here


def log_barrier(f: np.ndarray, f_flat: float, f_max: float) -> np.ndarray:
    """Paper's feature mapping: 0 for f <= f_flat, -ln(1 - (f - f_flat)/(f_max - f_flat)) in
    between, capped at 1 (reached before f_max, at u = 1 - 1/e) and 1 for f >= f_max."""
    u = (f - f_flat) * (1.0 / (f_max - f_flat))
    np.clip(u, 0.0, _U_SATURATE, out=u)
    return np.negative(np.log1p(np.negative(u, out=u), out=u), out=u)


def _plain(cfg: Any) -> dict[str, Any]:
    try:
        from omegaconf import DictConfig, OmegaConf

        if isinstance(cfg, DictConfig):
            return OmegaConf.to_container(cfg, resolve=True)  # type: ignore[return-value]
    except ImportError:  # pragma: no cover
        pass
    return dict(cfg)


def _num(cfg: Mapping[str, Any], key: str, path: str, *, minimum: float | None = None) -> float:
    val = cfg.get(key) if isinstance(cfg, Mapping) else None
    if isinstance(val, bool) or not isinstance(val, (int, float)) or not math.isfinite(val):
        raise ConfigError(f"costmap.{path}", f"expected a number, got {val!r}")
    if minimum is not None and val < minimum:
        raise ConfigError(f"costmap.{path}", f"expected a number >= {minimum}, got {val!r}")
    return float(val)


def parse_costmap_config(cfg: Any) -> dict[str, Any]:
    """Validate the ``costmap:`` block: window [m], weights, and (flat, max) per feature."""
    c = _plain(cfg)
    out: dict[str, Any] = {"window": _num(c, "window", "window", minimum=0.0)}
    fp = c.get("footprint") or {}
    out["footprint"] = (_num(fp, "tolerance", "footprint.tolerance", minimum=0.0),
                        _num(fp, "edge_step", "footprint.edge_step", minimum=0.0))
    weights = c.get("weights") or {}
    out["weights"] = {f: _num(weights, f, f"weights.{f}", minimum=0.0) for f in FEATURES}
    for f in FEATURES:
        lim = c.get(f) or {}
        lo, hi = _num(lim, "flat", f"{f}.flat"), _num(lim, "max", f"{f}.max")
        if not hi > lo:
            raise ConfigError(f"costmap.{f}", f"expected max > flat, got flat {lo}, max {hi}")
        out[f] = (lo, hi)
    return out


def window_cells(window: float, resolution: float) -> int:
    """Odd side [cells] of the square window of ``window`` [m] at ``resolution`` [m/cell]: the
    grid nodes within +-window/2 of the centre, i.e. the odd count whose pixels cover nearest
    ``window`` (ties: the larger), at least 3. The same ground at any resolution: 0.12 m is 7
    cells at 0.02 m (+-0.06 m), 3 at 0.04 m (+-0.04 m; 5 would reach 0.08 m), 13 at 0.01 m."""
    return 2 * max(1, math.floor(window / (2 * resolution) + 1e-6)) + 1


def edge_distance(z: np.ndarray, resolution: float, edge_step: float) -> NDArray[np.float32]:
    """Distance [m] from every node of the height grid z to the nearest edge node: a node
    with one of its 8 neighbours more than ``edge_step`` [m] lower (the last node of a top before
    a drop). Inf-free: a map without edges gets a large finite distance."""
    zf = z.astype(np.float32)
    low = cv2.erode(zf, np.ones((3, 3), np.uint8), borderType=cv2.BORDER_REPLICATE)
    edge = (zf - low) > edge_step
    if not edge.any():
        return np.full(z.shape, np.float32(1e3))
    dist = cv2.distanceTransform((~edge).astype(np.uint8), cv2.DIST_L2, cv2.DIST_MASK_PRECISE)
    return dist * np.float32(resolution)


class CostMap:
    """Per-cell terrain cost of a HeightMap and a vectorized lookup.

    Attributes:
        heightmap: the HeightMap it was computed from (same grid).
        window_cells: side of the height-deviation window [cells] (odd).
        features: raw feature grids ``{"height_deviation" [m], "slope" [rad],
            "curvature" [1/m]}``, each shaped like ``heightmap.z``.
        mapped: the same features after :func:`log_barrier`, in [0, 1].
        holes: bool grid, True below ``hole_below``.
        edge_distance: distance [m] from each node to the nearest drop edge (see footprint).
        footprint_radius: [m] foot radius plus landing tolerance.
        unsupported: bool grid, True where a foot centred there would overhang an edge.
        total: combined cost grid in [0, 1] (float32).
    """

    def __init__(self, heightmap: HeightMap, costmap_cfg: Any, foot_radius: float = 0.0) -> None:
        """foot_radius [m]: the robot's foot sphere (``robot.foot_radius``) for the footprint."""
        p = parse_costmap_config(costmap_cfg)
        hm = heightmap
        res = hm.resolution
        k = window_cells(p["window"], res)
        a = k // 2
        # float32 throughout (speed); centring keeps E[z^2] - E[z]^2 accurate to ~1e-4 m
        z = hm.z.astype(np.float32)
        z -= np.float32(np.mean(z, dtype=np.float64))
        border = cv2.BORDER_REPLICATE
        mean = cv2.boxFilter(z, cv2.CV_32F, (k, k), borderType=border)
        mean_sq = cv2.sqrBoxFilter(z, cv2.CV_32F, (k, k), borderType=border)
        # cv2's stubs type its results as integer | floating arrays; these are float32
        mean_sq -= mean * mean  # type: ignore[arg-type]
        np.maximum(mean_sq, 0.0, out=mean_sq)
        dev = np.sqrt(mean_sq, out=mean_sq)

        gx = cv2.Sobel(z, cv2.CV_32F, 1, 0, ksize=3, scale=1.0 / (8 * res), borderType=border)
        gy = cv2.Sobel(z, cv2.CV_32F, 0, 1, ksize=3, scale=1.0 / (8 * res), borderType=border)
        slope = np.arctan(cv2.magnitude(gx, gy))

        convex = np.subtract(z, mean, out=z)
        np.maximum(convex, 0.0, out=convex)
        convex *= np.float32(6.0 / (a * (a + 1) * res * res))

        self.heightmap = hm
        self.window_cells = k
        self.features: dict[str, NDArray[np.float32]] = {
            "height_deviation": dev, "slope": slope, "curvature": convex}
        self.mapped = {f: log_barrier(self.features[f], *p[f]) for f in FEATURES}
        w = p["weights"]
        w_sum = sum(w.values())
        total = np.zeros(hm.shape, np.float32)
        if w_sum > 0:
            for f in FEATURES:
                if w[f] > 0:
                    total = cv2.scaleAdd(  # type: ignore[assignment]  # float32 (cv2 stub: any)
                        self.mapped[f], w[f] / w_sum, total)
        np.clip(total, 0.0, 1.0, out=total)
        if hm.hole_below is not None:
            self.holes = hm.z < hm.hole_below
            total[self.holes] = 1.0
        else:
            self.holes = np.zeros(hm.shape, dtype=bool)
        tol, edge_step = p["footprint"]
        self.footprint_radius = float(foot_radius) + tol
        self.edge_distance = edge_distance(hm.z, res, edge_step)
        self.unsupported = self.edge_distance < self.footprint_radius - 1e-9
        # graded, 1 on the rim to 0.8 at the footprint radius, so that among bad cells the
        # search still prefers the one farther from the rim (our choice)
        band = 1.0 - 0.2 * self.edge_distance / max(self.footprint_radius, 1e-9)
        np.maximum(total, np.where(self.unsupported, band, 0.0).astype(np.float32), out=total)
        self.total = total
        for arr in (*self.features.values(), *self.mapped.values(), self.holes, self.total,
                    self.edge_distance, self.unsupported):
            arr.flags.writeable = False

    def cost(self, x: ArrayLike, y: ArrayLike) -> FloatArray:
        """Terrain cost in [0, 1] (0 safest) at ``(x, y)`` [m], bilinear between cells.

        ``x`` and ``y`` broadcast together (e.g. footholds of a CMA-ES population, ``(pop, k)``);
        the result has their shape. Points off the map take the nearest border cell's cost.
        """
        hm = self.heightmap
        return bilinear(self.total, hm.origin, hm.resolution, x, y)

    def feature(self, name: str, x: ArrayLike, y: ArrayLike) -> FloatArray:
        """A raw feature (see :attr:`features`) at ``(x, y)`` [m], bilinear like :meth:`cost`."""
        hm = self.heightmap
        return bilinear(self.features[name], hm.origin, hm.resolution, x, y)
