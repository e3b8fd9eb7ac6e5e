"""The stepping-stone field of paper.md section 8: square stones between two pallets over a pit.

Layout (world frame, walking along +x): the gap floor is at z = 0; the start pallet
(``pallet_size``, ``pallet_height`` high) is centred on (0, 0); the stones fill ``field_length``
after it, in two lanes under the left and right feet (y = +-``lane_y``), evenly spaced along x with
at least ``gap`` between stone edges; then the end pallet. Stone tops are ``stone_drop`` below the
pallet tops, each stone jittered in x, y, yaw and height. The default goal is the end pallet's
centre.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np

from locoplan.errors import TerrainError
from locoplan.terrain import validate as v
from locoplan.terrain.generators import MARGIN, common, get, grid
from locoplan.terrain.heightmap import HeightMap
from locoplan.terrain.primitives import Block, rect


def _box(z: np.ndarray, xs: np.ndarray, ys: np.ndarray, cx: float, cy: float, lx: float,
         ly: float, top: float, yaw: float = 0.0) -> Block:
    """Raise ``z`` in place to ``top`` [m] inside a box of ``lx`` x ``ly`` [m] centred at
    (cx, cy) [m] and turned by ``yaw`` [rad]; return that box as a Block."""
    r = 0.5 * np.hypot(lx, ly)
    ix = slice(np.searchsorted(xs, cx - r), np.searchsorted(xs, cx + r, side="right"))
    iy = slice(np.searchsorted(ys, cy - r), np.searchsorted(ys, cy + r, side="right"))
    dx = xs[ix][None, :] - cx
    dy = ys[iy][:, None] - cy
    c, s = np.cos(yaw), np.sin(yaw)
    u, w = c * dx + s * dy, -s * dx + c * dy
    inside = (np.abs(u) <= lx / 2 + 1e-9) & (np.abs(w) <= ly / 2 + 1e-9)
    sub = z[iy, ix]
    sub[inside] = np.maximum(sub[inside], top)
    return Block(x=float(cx), y=float(cy), length=float(lx), width=float(ly), yaw=float(yaw),
                 top=float(top))


def stepping_stones(cfg: Mapping[str, Any], rng: np.random.Generator) -> HeightMap:
    """Build the stepping-stone field; draws come from ``rng`` unless ``terrain.seed`` is set."""
    c = common(cfg)
    size = v.number(get(cfg, "stone_size"), v.key("stone_size"), positive=True)
    min_gap = v.number(get(cfg, "gap"), v.key("gap"), positive=True)
    length = v.number(get(cfg, "field_length"), v.key("field_length"), positive=True)
    lane_y = v.number(get(cfg, "lane_y"), v.key("lane_y"))
    pos_j = v.number(get(cfg, "pos_jitter"), v.key("pos_jitter"))
    yaw_j = v.number(get(cfg, "yaw_jitter"), v.key("yaw_jitter"))
    h_j = v.number(get(cfg, "height_jitter"), v.key("height_jitter"))
    pl, pw = v.xy(get(cfg, "pallet_size"), v.key("pallet_size"))
    top = v.number(get(cfg, "pallet_height"), v.key("pallet_height"), positive=True)
    drop = v.number(get(cfg, "stone_drop"), v.key("stone_drop"))
    seed = v.optional_seed(get(cfg, "seed"), v.key("seed"))
    for name, val in (("pos_jitter", pos_j), ("yaw_jitter", yaw_j), ("height_jitter", h_j)):
        if val < 0:
            raise TerrainError(f"{v.key(name)} {val}", "expected a number >= 0")
    if pl <= 0 or pw <= 0:
        raise TerrainError(v.key("pallet_size"), f"expected a positive [length, width], got "
                           f"{[pl, pw]}")
    n = int(np.floor((length - min_gap) / (size + min_gap) + 1e-9))
    if n < 1:
        raise TerrainError(f"{v.key('field_length')} {length}", f"expected room for at least one "
                           f"{size} m stone with {min_gap} m gaps on either side")
    hole = c["hole_below"]
    stone_low = top - drop - h_j
    if hole is not None and not 0.0 < hole < stone_low:
        raise TerrainError(f"{v.key('hole_below')} {hole}", f"expected a height between the gap "
                           f"floor 0 m and the lowest possible stone top {stone_low:.3f} m")

    field_x0 = pl / 2
    end_x0 = field_x0 + length
    goal = c["goal_x"] if c["goal_x"] is not None else end_x0 + pl / 2
    sx = c["start"][0]
    half_w = max(c["width"] / 2, pw / 2, abs(lane_y) + size)
    xs, ys = grid(sx - MARGIN, max(goal, end_x0 + pl) + MARGIN, -half_w, half_w, c["resolution"])
    z = np.zeros((ys.size, xs.size))
    blocks = [rect(xs[0], xs[-1], ys[0], ys[-1], 0.0),  # the pit floor
              _box(z, xs, ys, 0.0, 0.0, pl, pw, top),
              _box(z, xs, ys, end_x0 + pl / 2, 0.0, pl, pw, top)]

    draw = np.random.default_rng(seed) if seed is not None else rng
    jitter = draw.uniform(-1.0, 1.0, size=(2, n, 4))  # lane, stone, (dx, dy, yaw, dz)
    spacing = (length - n * size) / (n + 1)  # equal gaps between pallets and stones
    for lane, y_lane in enumerate((lane_y, -lane_y)):
        for k in range(n):
            dx, dy, dyaw, dz = jitter[lane, k]
            cx = field_x0 + spacing + size / 2 + k * (size + spacing) + pos_j * dx
            blocks.append(_box(z, xs, ys, cx, y_lane + pos_j * dy, size, size,
                               top - drop + h_j * dz, yaw=yaw_j * dyaw))
    return HeightMap(z=z, resolution=c["resolution"], origin=(xs[0], ys[0]), start=c["start"],
                     goal_x=goal, hole_below=hole, name="stepping_stones", blocks=tuple(blocks))
