"""Every figure locoplan draws, and the one function that saves them (issue 11).

The modules that own the data choose what to draw and hand it here as arrays and labels:

- :func:`trial_top_figure`, :func:`trial_side_figure`: a trial's trial.png and side.png
  (experiment/pictures.py: from a trial folder's files);
- :func:`sweep_figure`: a sweep report's plot_<key>.png (experiment/report.py);
- :func:`plan_figure`: plan.png of ``locoplan plan`` (planning/plan_io.py);
- :func:`map_error_figure`: map_seen.png, the map a planner saw against the truth
  (perturb/map.py);
- :func:`terrain_figure`: terrain.png, a height map and its cost map (terrain/picture.py).

:func:`save_png` writes any of them through the atomic writer of locoplan/outdir.py.

Matplotlib's object API only (a ``Figure`` with its own Agg canvas): no pyplot, no backend
switch, no global state, so that sweep workers and tests draw side by side. matplotlib is
imported inside the functions that draw: importing this module costs nothing (a trial that
draws nothing never loads matplotlib; see the sweep's ``preload_kept``). This module imports
no other locoplan package but outdir, so that planning/, terrain/, perturb/ and experiment/
all use it without importing each other.
"""

from __future__ import annotations

import io
import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from locoplan.outdir import atomic_write_bytes

if TYPE_CHECKING:
    from matplotlib.figure import Figure as Figure  # re-exported for the callers' annotations

Window = tuple[float, float, float, float]
"""``(x0, x1, y0, y1)`` [m]."""

TRIAL_DPI = 100  # [pixels per inch] of trial.png and side.png (our choice: < 300 kB each)
SWEEP_DPI = 110  # plot_<key>.png
PLAN_DPI = 120  # plan.png
MAP_DPI = 100  # map_seen.png
TERRAIN_DPI = 110  # terrain.png
LEG_COLOURS = ("tab:blue", "tab:orange", "tab:green", "tab:purple", "tab:brown", "tab:pink")
"""A trial picture's colour of each leg, in the trajectory's leg order."""
PLAN_LEG_COLOURS = {"lf": "tab:orange", "rf": "tab:pink", "lh": "tab:cyan", "rh": "white"}
"""plan.png's colour of each leg's footholds."""


def new_figure(figsize: tuple[float, float], **options: Any) -> Figure:
    """A matplotlib Figure of ``figsize`` [in] with its own Agg canvas (``options``: Figure's,
    e.g. ``layout="constrained"``)."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=figsize, **options)
    FigureCanvasAgg(fig)
    return fig


def save_png(fig: Figure, path: Path | str, *, dpi: float) -> Path:
    """Render ``fig`` as a PNG of ``dpi`` in memory and write it to ``path`` atomically (the old
    file or the whole new one; a failed write is a WriteError naming ``path``). Returns the
    path."""
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=dpi)
    atomic_write_bytes(path, buf.getvalue())
    return Path(path)


@dataclass(frozen=True)
class Grid:
    """A grid drawn as an image: ``values`` (rows along y, from y0 up), ``extent`` where the
    image spans, (x0, x1, y0, y1) [m], ``title`` of its panel, ``label`` of its colour bar,
    ``style`` imshow's options (cmap, vmin, vmax)."""

    values: NDArray
    extent: Window
    title: str
    label: str
    style: dict[str, Any] = field(default_factory=dict)


def _image(ax: Any, grid: Grid) -> Any:
    """``grid`` drawn on ``ax``; returns the image (for its colour bar)."""
    return ax.imshow(grid.values, origin="lower", extent=grid.extent, interpolation="nearest",
                     **grid.style)


def _colour(i: int) -> str:
    return LEG_COLOURS[i % len(LEG_COLOURS)]


# ---------------------------------------------------------------- a trial's pictures


@dataclass(frozen=True)
class EndPoint:
    """Where a trial ended: the CoM [m] at time t [s], the reason, and the point [m] its detail
    names (None: none)."""

    x: float
    y: float
    z: float
    t: float
    reason: str
    where: tuple[float, float, float] | None = None


@dataclass(frozen=True)
class TopView:
    """What trial.png shows: ``panels`` (stacked, top first) inside ``window``; per leg (in the
    order of ``legs``): the planned footholds and the actual touch-downs, (K, 2) x, y [m]; the
    feet's paths (N, legs, 2) and the CoM's (N, 2); the start, the goal line, the end."""

    panels: Sequence[Grid]
    window: Window
    legs: Sequence[str]
    planned: Sequence[NDArray]
    touchdowns: Sequence[NDArray]
    feet: NDArray
    com: NDArray
    start: tuple[float, float]
    goal_x: float
    end: EndPoint
    title: str


def trial_top_figure(v: TopView) -> Figure:
    """trial.png: one panel per grid of ``v``, stacked, sharing the walked window, each with
    the marks of :class:`TopView`; the colour bars beside, the legend above the first."""
    x0, x1, y0, y1 = v.window
    width, left, right = 10.0, 0.8, 1.3  # [in]
    panel_h = max(1.6, min(4.0, (width - left - right) * (y1 - y0) / (x1 - x0)))
    top, bottom, gap = 1.05, 0.55, 0.35  # [in]
    n = len(v.panels)
    height = top + bottom + panel_h * n + gap * (n - 1)
    fig = new_figure((width, height))
    fig.subplots_adjust(left=left / width, right=1 - right / width, top=1 - top / height,
                        bottom=bottom / height, hspace=gap / panel_h)
    axes = fig.subplots(n, 1, sharex=True, sharey=True, squeeze=False)[:, 0]
    end = v.end
    for ax, grid in zip(axes, v.panels, strict=True):
        im = _image(ax, grid)
        fig.colorbar(im, cax=ax.inset_axes((1.015, 0.0, 0.02, 1.0)), label=grid.label)
        for i, leg in enumerate(v.legs):
            p, a = v.planned[i], v.touchdowns[i]
            ax.plot(p[:, 0], p[:, 1], "x", color=_colour(i), ms=6, mew=1.5)
            ax.plot(a[:, 0], a[:, 1], "o", color=_colour(i), ms=6, mfc="none", mew=1.2,
                    label=leg)
        for i in range(len(v.legs)):
            ax.plot(v.feet[:, i, 0], v.feet[:, i, 1], "-", color=_colour(i), lw=0.7, alpha=0.7)
        ax.plot(v.com[:, 0], v.com[:, 1], "-", color="white", lw=2.2)
        ax.plot(v.com[:, 0], v.com[:, 1], "-", color="black", lw=1.0, label="CoM path")
        sx, sy = v.start
        ax.plot([sx], [sy], "s", color="white", mec="black", ms=6, label="start")
        if x0 <= v.goal_x <= x1:
            ax.axvline(v.goal_x, color="cyan", ls="--", lw=1.5, label="goal")
        ax.plot([end.x], [end.y], "*", color="red", mec="white", ms=16, label=f"end: {end.reason}")
        if end.where is not None:
            ax.plot([end.where[0]], [end.where[1]], "X", color="red", mec="white", ms=11,
                    label="detail's point")
        ax.set_xlim(x0, x1)
        ax.set_ylim(y0, y1)
        ax.set_aspect("equal")
        ax.set_ylabel("y [m]")
        ax.set_title(grid.title, fontsize=9, loc="left")
    axes[-1].set_xlabel("x [m]")
    axes[0].legend(loc="lower right", bbox_to_anchor=(1.0, 1.0), fontsize=7, ncol=5,
                   framealpha=0.8)
    fig.suptitle(v.title + "\nx planned foothold, o actual touch-down (colour: the leg); "
                 "red star: the CoM at the end; red X: the point the detail names", fontsize=9)
    return fig


@dataclass(frozen=True)
class SideView:
    """What side.png shows. Against x (within ``x_window``): the terrain under the CoM path
    (``ground``, at ``com``'s x, sorted by ``order``) above ``base`` [m], under each foot's
    track (``feet_ground``, (N, legs)), the soles ``feet`` (N, legs, 2: x, sole z) and the CoM
    ``com`` (N, 3: x, -, z). Against time ``t``: the CoM height, the soles' heights, ``roll``
    and ``pitch`` [rad] with ``fall_angle`` [rad] as lines when not None. Per leg: planned and
    actual touch-downs ((K, 3): x, t, z)."""

    x_window: tuple[float, float]
    t: NDArray
    com: NDArray
    ground: NDArray
    order: NDArray
    base: float
    legs: Sequence[str]
    feet: NDArray
    feet_ground: NDArray
    planned: Sequence[NDArray]
    touchdowns: Sequence[NDArray]
    roll: NDArray
    pitch: NDArray
    fall_angle: float | None
    goal_x: float
    end: EndPoint
    title: str


def trial_side_figure(v: SideView) -> Figure:
    """side.png: the side view against x, then the CoM height, the soles' heights and the
    trunk's roll and pitch against time (see :class:`SideView`)."""
    x0, x1 = v.x_window
    t, com, end = v.t, v.com, v.end
    fig = new_figure((10, 10))
    fig.subplots_adjust(left=0.08, right=0.98, top=0.90, bottom=0.05, hspace=0.45)
    ax_x, ax_c, ax_f, ax_a = fig.subplots(4, 1, height_ratios=(1.5, 0.7, 1.2, 0.9))
    # against x: terrain under the CoM path and under each foot's track
    o = v.order
    ax_x.fill_between(com[o, 0], v.base, v.ground[o], color="0.82", label="terrain under CoM")
    ax_x.plot(com[o, 0], v.ground[o], "-", color="0.45", lw=1)
    for i, leg in enumerate(v.legs):
        f = v.feet[:, i]
        ax_x.plot(f[:, 0], v.feet_ground[:, i], ":", color=_colour(i), lw=0.8)
        ax_x.plot(f[:, 0], f[:, 1], "-", color=_colour(i), lw=1, label=f"{leg} sole")
    ax_x.plot(com[:, 0], com[:, 2], "-", color="black", lw=1.5, label="CoM")
    for ax, col in ((ax_x, 0), (ax_f, 1)):  # x or t against z
        for i in range(len(v.legs)):
            p, a = v.planned[i], v.touchdowns[i]
            ax.plot(p[:, col], p[:, 2], "x", color=_colour(i), ms=6, mew=1.5)
            ax.plot(a[:, col], a[:, 2], "o", color=_colour(i), ms=6, mfc="none", mew=1.2)
    if x0 <= v.goal_x <= x1:
        ax_x.axvline(v.goal_x, color="cyan", ls="--", lw=1.5, label="goal")
    ax_x.axvline(end.x, color="red", ls="--", lw=1)
    ax_x.plot([end.x], [end.z], "*", color="red", mec="white", ms=14, label=f"end: {end.reason}")
    if end.where is not None:
        ax_x.plot([end.where[0]], [end.where[2]], "X", color="red", mec="white", ms=10,
                  label="detail's point")
    ax_x.set(xlim=(x0, x1), xlabel="x [m]", ylabel="z [m]")
    ax_x.set_title("side view; dotted: terrain under each foot", fontsize=9, loc="left")
    ax_x.legend(loc="lower right", bbox_to_anchor=(1.0, 1.0), fontsize=7, ncol=5,
                framealpha=0.8)
    # against time
    ax_c.plot(t, com[:, 2], "-", color="black", lw=1.2)
    ax_c.set_ylabel("CoM z [m]")
    for i, leg in enumerate(v.legs):
        ax_f.plot(t, v.feet[:, i, 1], "-", color=_colour(i), lw=1, label=leg)
    ax_f.set_ylabel("sole z [m]")
    ax_f.set_title("feet: x planned touch-down (at its planned time), o actual",
                   fontsize=9, loc="left")
    ax_f.legend(loc="lower right", bbox_to_anchor=(1.0, 1.0), fontsize=7, ncol=len(v.legs),
                framealpha=0.8)
    ax_a.plot(t, np.degrees(v.roll), "-", color="tab:red", lw=1, label="roll")
    ax_a.plot(t, np.degrees(v.pitch), "-", color="tab:blue", lw=1, label="pitch")
    if v.fall_angle is not None:
        for s in (-1, 1):
            ax_a.axhline(s * math.degrees(v.fall_angle), color="0.3", ls=":", lw=1)
    ax_a.set(ylabel="trunk [deg]", xlabel="time [s]")
    ax_a.legend(loc="lower right", bbox_to_anchor=(1.0, 1.0), fontsize=7, ncol=2,
                framealpha=0.8)
    for ax in (ax_c, ax_f, ax_a):
        ax.axvline(end.t, color="red", ls="--", lw=1)
        ax.grid(alpha=0.3)
        if ax is not ax_a:
            ax.sharex(ax_a)
    ax_a.set_xlim(float(t[0]), float(t[-1]) + 0.02 * max(float(t[-1] - t[0]), 1e-3))
    ax_x.grid(alpha=0.3)
    fig.suptitle(v.title, fontsize=9)
    return fig


# ---------------------------------------------------------------- a sweep's report


@dataclass(frozen=True)
class SweepSeries:
    """One line (or set of bars) of a sweep plot: per x value (numbers, or one label per bar),
    the success rate with its interval's distances below and above, the successes of the
    trials, the mean speed of the successes and its std [cm/s] (NaN: none)."""

    label: str
    x: Sequence[Any]
    rate: Sequence[float]
    rate_below: Sequence[float]
    rate_above: Sequence[float]
    successes: Sequence[int]
    trials: Sequence[int]
    speed: Sequence[float]
    speed_std: Sequence[float]


def sweep_figure(key: str | None, series: Sequence[SweepSeries]) -> Figure:
    """plot_<key>.png: success rate (with its 95 % Wilson interval) and speed against the swept
    ``key``, one line per series; bars, one per series, when ``key`` is None."""
    fig = new_figure((10, 4))
    ax_s, ax_v = fig.subplots(1, 2)
    bars = key is None
    opts: dict[str, Any] = {} if bars else {"marker": "o", "capsize": 3}
    for s in series:
        err = [list(s.rate_below), list(s.rate_above)]
        if bars:
            drawn = ax_s.bar(s.x, s.rate, yerr=err, label=s.label)
            ax_s.bar_label(drawn, labels=[f"{int(k)}/{int(n)}" for k, n in  # above the interval
                                          zip(s.successes, s.trials, strict=True)],
                           padding=2, fontsize=8)
            # a planner without successes keeps its place on the axis, marked
            drawn = ax_v.bar(s.x, [0.0 if math.isnan(v) else v for v in s.speed],
                             yerr=[0.0 if math.isnan(v) else v for v in s.speed_std],
                             label=s.label)
            ax_v.bar_label(drawn, labels=["no successes" if math.isnan(v) else ""
                                          for v in s.speed], padding=2, fontsize=8)
        else:
            ax_s.errorbar(s.x, s.rate, yerr=err, label=s.label, **opts)
            ax_v.errorbar(s.x, s.speed, yerr=[0.0 if math.isnan(v) else v for v in s.speed_std],
                          label=s.label, **opts)
    ax_s.set(ylabel="success rate (95 % Wilson interval)", ylim=(0, 1.12))
    ax_v.set(ylabel="mean speed of successes [cm/s] (± std)")
    for ax in (ax_s, ax_v):
        ax.set_xlabel(key or "planner")
        ax.grid(alpha=0.3)
        if bars:  # one bar per label: slanted, so that long names do not overlap
            ax.tick_params(axis="x", labelrotation=30, labelsize=8)
            for tick in ax.get_xticklabels():
                tick.set(ha="right", rotation_mode="anchor")
    if not bars:  # the bars are labelled on the axis already
        ax_s.legend(fontsize=8)
    fig.tight_layout()
    return fig


# ---------------------------------------------------------------- plans, maps, terrains


def plan_figure(cost: Grid, window: Window, com: NDArray, cop: NDArray,
                footholds: dict[str, NDArray]) -> Figure:
    """plan.png: the cost map in ``window``, the planned CoM and CoP paths ((N, 2) x, y [m])
    and each leg's footholds ((K, 2); colours :data:`PLAN_LEG_COLOURS`)."""
    x0, x1, y0, y1 = window
    fig = new_figure((max(6.0, 2.5 * (x1 - x0)), max(3.0, 2.5 * (y1 - y0))))
    ax = fig.subplots()
    fig.colorbar(_image(ax, cost), ax=ax, label=cost.label)
    ax.plot(com[:, 0], com[:, 1], "w-", lw=1.5, label="CoM")
    ax.plot(cop[:, 0], cop[:, 1], "r-", lw=1.0, label="CoP")
    for leg, c in PLAN_LEG_COLOURS.items():
        a = footholds.get(leg)
        if a is not None and len(a):
            ax.plot(a[:, 0], a[:, 1], "o", mfc="none", mec=c, ms=7, mew=1.5, label=leg)
    ax.set_xlim(x0, x1)
    ax.set_ylim(y0, y1)
    ax.set_aspect("equal")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.legend(loc="upper right", fontsize=7, ncol=3)
    fig.tight_layout()
    return fig


def map_error_figure(panels: Sequence[Grid], com_path: NDArray | None = None) -> Figure:
    """map_seen.png: ``panels`` (the true map, the seen one, their difference) stacked, sharing
    the first one's extent, each with the CoM path ((N, 2+) x, y [m]) when given."""
    ext = panels[0].extent
    aspect = (ext[3] - ext[2]) / max(ext[1] - ext[0], 1e-9)
    fig = new_figure((9.0, 3 * max(1.2, 9.0 * aspect * 0.85) + 0.6), layout="constrained")
    axes = fig.subplots(len(panels), 1, sharex=True, sharey=True)
    for ax, grid in zip(axes, panels, strict=True):
        fig.colorbar(_image(ax, grid), ax=ax, label=grid.label, shrink=0.9)
        if com_path is not None and len(com_path):
            ax.plot(com_path[:, 0], com_path[:, 1], "k-", lw=1)
        ax.set_title(grid.title)
        ax.set_ylabel("y [m]")
        ax.set_aspect("equal")
    axes[-1].set_xlabel("x [m]")
    return fig


def terrain_figure(panels: Sequence[Grid], start: tuple[float, float], goal_x: float,
                   holes: tuple[NDArray, NDArray, NDArray] | None, title: str) -> Figure:
    """terrain.png: ``panels`` (the heights, the cost) side by side, the first one's extent;
    on each the start (a red dot in the robot's 1.0 x 0.5 m footprint) and the goal (a dashed
    cyan line at ``goal_x``); ``holes`` (xs, ys, mask) outlined in black on the first."""
    from matplotlib.patches import Rectangle

    ext = panels[0].extent
    aspect = (ext[3] - ext[2]) / max(ext[1] - ext[0], 1e-9)
    width = 12.0
    fig = new_figure((width, max(2.5, width / 2 * aspect + 1.2)), layout="constrained")
    axes = fig.subplots(1, len(panels), sharex=True, sharey=True)
    sx, sy = start
    for ax, grid in zip(axes, panels, strict=True):
        fig.colorbar(_image(ax, grid), ax=ax, label=grid.label, shrink=0.9)
        ax.add_patch(Rectangle((sx - 0.5, sy - 0.25), 1.0, 0.5, fill=False, ec="red", lw=1.2))
        ax.plot([sx], [sy], "o", color="red", ms=5, label="start")
        ax.axvline(goal_x, color="cyan", ls="--", lw=1.5, label="goal")
        ax.set_title(grid.title)
        ax.set_xlabel("x [m]")
        ax.set_aspect("equal")
    if holes is not None:
        xs, ys, mask = holes
        axes[0].contour(xs, ys, mask.astype(float), levels=[0.5], colors="black",
                        linewidths=0.8)
    axes[0].set_ylabel("y [m]")
    axes[0].legend(loc="upper right", fontsize=8)
    fig.suptitle(title)
    return fig
