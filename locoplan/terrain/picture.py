"""terrain.png: the heightmap and its cost map side by side, with the start and the goal (drawn
by locoplan/plots.py)."""

from __future__ import annotations

from pathlib import Path

from locoplan import plots
from locoplan.terrain.costmap import CostMap


def write_terrain_picture(costmap: CostMap, path: str | Path, *,
                          dpi: int = plots.TERRAIN_DPI) -> Path:
    """Write a PNG of ``costmap.heightmap`` (left) and ``costmap.total`` (right) to ``path``
    (its folder created if need be).

    The start is a red dot in the robot's 1.0 x 0.5 m footprint, the goal a dashed cyan line at
    ``goal_x``; holes (cost 1) are outlined in black on the heightmap. Returns the path written.
    """
    hm = costmap.heightmap
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    extent = (hm.x_min, hm.x_max, hm.y_min, hm.y_max)
    panels = (plots.Grid(hm.z, extent, "terrain", "height [m]", {"cmap": "terrain"}),
              plots.Grid(costmap.total, extent, "cost map (0 safe, 1 worst)", "cost [-]",
                         {"cmap": "magma", "vmin": 0.0, "vmax": 1.0}))
    holes = (hm.xs(), hm.ys(), costmap.holes) if costmap.holes.any() else None
    fig = plots.terrain_figure(panels, hm.start, hm.goal_x, holes, hm.name)
    return plots.save_png(fig, path, dpi=dpi)
