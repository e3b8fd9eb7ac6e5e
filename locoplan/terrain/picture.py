"""terrain.png: the heightmap and its cost map side by side, with the start and the goal."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from locoplan.terrain.costmap import CostMap


def write_terrain_picture(costmap: CostMap, path: str | Path, *, dpi: int = 110) -> Path:
    """Write a PNG of ``costmap.heightmap`` (left) and ``costmap.total`` (right) to ``path``.

    The start is a red dot in the robot's 1.0 x 0.5 m footprint, the goal a dashed cyan line at
    ``goal_x``; holes (cost 1) are outlined in black on the heightmap. Returns the path written.
    Uses matplotlib's object API (no pyplot, no global state), safe in worker processes.
    """
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure
    from matplotlib.patches import Rectangle

    hm = costmap.heightmap
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    extent = (hm.x_min, hm.x_max, hm.y_min, hm.y_max)
    aspect = (hm.y_max - hm.y_min) / max(hm.x_max - hm.x_min, 1e-9)
    width = 12.0
    fig = Figure(figsize=(width, max(2.5, width / 2 * aspect + 1.2)), layout="constrained")
    FigureCanvasAgg(fig)
    axes = fig.subplots(1, 2, sharex=True, sharey=True)
    panels: tuple[tuple[Any, str, str, dict[str, Any]], ...] = (
        (hm.z, "terrain", "height [m]", {"cmap": "terrain"}),
        (costmap.total, "cost map (0 safe, 1 worst)", "cost [-]",
         {"cmap": "magma", "vmin": 0.0, "vmax": 1.0}))
    for ax, (grid, title, label, kw) in zip(axes, panels, strict=True):
        im = ax.imshow(grid, origin="lower", extent=extent, interpolation="nearest", **kw)
        fig.colorbar(im, ax=ax, label=label, shrink=0.9)
        sx, sy = hm.start
        ax.add_patch(Rectangle((sx - 0.5, sy - 0.25), 1.0, 0.5, fill=False, ec="red", lw=1.2))
        ax.plot([sx], [sy], "o", color="red", ms=5, label="start")
        ax.axvline(hm.goal_x, color="cyan", ls="--", lw=1.5, label="goal")
        ax.set_title(title)
        ax.set_xlabel("x [m]")
        ax.set_aspect("equal")
    if costmap.holes.any():
        axes[0].contour(hm.xs(), hm.ys(), costmap.holes.astype(float), levels=[0.5],
                        colors="black", linewidths=0.8)
    axes[0].set_ylabel("y [m]")
    axes[0].legend(loc="upper right", fontsize=8)
    fig.suptitle(hm.name)
    from locoplan.outdir import write_figure

    write_figure(fig, path, dpi=dpi)
    return path
