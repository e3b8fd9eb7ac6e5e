"""The authors' stepping-stone field, as paper.md section 10 gives their terrain server's
rectangles.

paper.md lists each rectangle's (x, y) centre "before a 0.12 m x-offset", its yaw [rad] and its
top, "everything shifted by z -0.14 (so the platforms sit at 0)". Our reading of the offset: the
terrain server declared the rectangles at the listed x and then translated them by +0.12 m, so
the world x of every rectangle is the listed x + :data:`X_OFFSET`. It applies to all rectangles
(platforms and stones alike), so its sign only places the field relative to the world origin, not
the stones relative to the platforms (applied to the stones alone it would push the last stone
into the end platform). World frame, walking along +x, after both shifts:

- start platform 1.2 x 0.8 m centred on (0.12, 0), top z 0;
- 7 stones of 22 x 22 cm, tops at -0.08, centres (listed x + 0.12, y) turned by the listed yaw;
- end platform 1.2 x 0.8 m turned by 90 deg (0.8 m long in x, 1.2 m wide in y) centred on
  (2.13, 0), top z 0, here extended along +x by ``end_extension`` (our choice) so that all four
  feet stand on it when the CoM passes the goal; near edge x = 1.73;
- the floor at -0.24 everywhere else.

Knobs beyond the paper (defaults give exactly the authors' field): ``pos_jitter`` [m] and
``yaw_jitter`` [rad] move each stone by a uniform draw (from the trial rng, or from
``default_rng(terrain.seed)``); with both 0 nothing is drawn and the field is the same for every
trial seed.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np

from locoplan.errors import TerrainError
from locoplan.terrain import validate as v
from locoplan.terrain.generators import MARGIN, common, get, grid
from locoplan.terrain.heightmap import HeightMap
from locoplan.terrain.primitives import rect
from locoplan.terrain.stones import _box

X_OFFSET = 0.12
"""[m] added to every listed x centre (paper.md section 10: "centres before a 0.12 m x-offset")."""

Z_SHIFT = -0.14
"""[m] added to every listed top (paper.md section 10: the platforms then sit at 0)."""

PLATFORM_SIZE = (1.2, 0.8)
"""[m] length x width of both platforms as declared (before the end platform's yaw)."""

START_PLATFORM = (0.0, 0.0, 0.0, 0.14)
"""Listed (x, y, yaw, top) of the start platform."""

END_PLATFORM = (2.01, 0.0, np.pi / 2, 0.14)
"""Listed (x, y, yaw, top) of the end platform (yawed 90 deg: 0.8 m in x, 1.2 m in y)."""

STONE_SIZE = 0.22
"""[m] side of the square stones."""

STONE_TOP = 0.06
"""[m] listed top of every stone (8 cm below the platforms)."""

STONES = ((0.85, 0.28, 0.44), (0.815, -0.25, -0.44), (1.17, 0.16, 0.35), (1.13, -0.24, -0.21),
          (1.39, 0.43, 0.73), (1.46, 0.10, 0.0), (1.40, -0.30, -0.1))
"""Listed (x, y, yaw) centres of the 7 stones [m, m, rad]."""

FLOOR = -0.10
"""[m] listed floor height (24 cm below the platforms)."""

GOAL_ONTO_END = 0.6
"""[m] default goal distance onto the end platform from its near edge (our choice): a hind foot
is 0.37 m behind the CoM at the nominal stance and up to half a stride (0.18 m at the default
crawl: 0.15 m/s x 2.4 s cycle / 2) further back, plus 5 cm."""


def end_platform_x(end_extension: float) -> tuple[float, float]:
    """World x of the end platform's near and far edges [m] with the given extension."""
    cx = END_PLATFORM[0] + X_OFFSET
    half = PLATFORM_SIZE[1] / 2  # yawed 90 deg: its width lies along x
    return cx - half, cx + half + end_extension


def paper_stones(cfg: Mapping[str, Any], rng: np.random.Generator) -> HeightMap:
    """Build the authors' field (see the module docstring); draws only when a jitter is > 0."""
    c = common(cfg)
    ext = v.number(get(cfg, "end_extension"), v.key("end_extension"))
    pos_j = v.number(get(cfg, "pos_jitter"), v.key("pos_jitter"))
    yaw_j = v.number(get(cfg, "yaw_jitter"), v.key("yaw_jitter"))
    seed = v.optional_seed(get(cfg, "seed"), v.key("seed"))
    for name, val in (("end_extension", ext), ("pos_jitter", pos_j), ("yaw_jitter", yaw_j)):
        if val < 0:
            raise TerrainError(f"{v.key(name)} {val}", "expected a number >= 0")
    floor, stone_top = round(FLOOR + Z_SHIFT, 9), round(STONE_TOP + Z_SHIFT, 9)
    hole = c["hole_below"]
    if hole is not None and not floor < hole < stone_top:
        raise TerrainError(f"{v.key('hole_below')} {hole}", f"expected a height between the "
                           f"floor {floor:.2f} m and the stone tops {stone_top:.2f} m")

    near, far = end_platform_x(ext)
    goal = c["goal_x"] if c["goal_x"] is not None else round(near + GOAL_ONTO_END, 9)
    half_w = max(c["width"] / 2, PLATFORM_SIZE[0] / 2)
    xs, ys = grid(c["start"][0] - MARGIN, max(goal, far) + MARGIN, -half_w, half_w,
                  c["resolution"])
    z = np.full((ys.size, xs.size), floor)
    blocks = [rect(xs[0], xs[-1], ys[0], ys[-1], floor)]
    pl, pw = PLATFORM_SIZE
    sx, sy, syaw, stop = START_PLATFORM
    blocks.append(_box(z, xs, ys, sx + X_OFFSET, sy, pl, pw, round(stop + Z_SHIFT, 9), yaw=syaw))
    ex, ey, eyaw, etop = END_PLATFORM
    etop = round(etop + Z_SHIFT, 9)
    blocks.append(_box(z, xs, ys, ex + X_OFFSET, ey, pl, pw, etop, yaw=eyaw))
    if ext > 0:  # the extension: as wide in y (1.2 m), from the far edge on along +x
        blocks.append(_box(z, xs, ys, far - ext / 2, ey, ext, pl, etop))

    jitter = np.zeros((len(STONES), 3))  # (dx, dy, dyaw) per stone
    if pos_j > 0 or yaw_j > 0:
        draw = np.random.default_rng(seed) if seed is not None else rng
        jitter = draw.uniform(-1.0, 1.0, size=jitter.shape) * [pos_j, pos_j, yaw_j]
    for (x, y, yaw), (dx, dy, dyaw) in zip(STONES, jitter, strict=True):
        blocks.append(_box(z, xs, ys, x + X_OFFSET + dx, y + dy, STONE_SIZE, STONE_SIZE,
                           stone_top, yaw=yaw + dyaw))
    return HeightMap(z=z, resolution=c["resolution"], origin=(xs[0], ys[0]), start=c["start"],
                     goal_x=goal, hole_below=hole, name="paper_stones", blocks=tuple(blocks))
