"""The HeightMap as a MuJoCo height field: the same ground the planner's cost map sees (or, with
``geoms``, the map's exact blocks as box geoms: terrain/primitives.py).

MuJoCo stores an hfield as ``nrow x ncol`` elevations normalized to [0, 1]; a vertex's world
height is ``geom_z + elevation * size[2]``, vertex (row r, column c) sits at
``x = geom_x - size[0] + c * 2 size[0] / (ncol - 1)``, ``y = geom_y - size[1] + r * 2 size[1] /
(nrow - 1)`` (row 0 is the smallest y, as in HeightMap.z). So with ``size[2] = z.max() - z.min()``,
the geom at ``z.min()`` and centred on the map, the vertices are exactly the HeightMap's nodes.
Between nodes MuJoCo interpolates on two triangles per cell, the HeightMap bilinearly: they agree
wherever a cell is planar (``z00 + z11 == z10 + z01``), e.g. on flat tops, steps and ramps.
"""

from __future__ import annotations

from collections.abc import Sequence

import mujoco
import numpy as np

from locoplan.terrain.heightmap import HeightMap

MIN_ELEVATION_RANGE = 1e-6
"""[m] size[2] used for perfectly flat maps (MuJoCo needs a positive elevation scale)."""


DEFAULT_FRICTION = 0.7
"""The terrain's sliding friction coefficient mu by default (T-RO's 0.7, paper.md section 7)."""


def add_terrain(spec: mujoco.MjSpec, hm: HeightMap, *, friction: float = DEFAULT_FRICTION,
                base_thickness: float = 0.5, name: str = "terrain",
                rgba: Sequence[float] = (0.55, 0.5, 0.45, 1.0), geoms: bool = False) -> None:
    """Add ``hm`` to ``spec`` as an hfield asset and a static geom named ``name``, or (``geoms``
    and ``hm.blocks`` not None) as its blocks: static box geoms ``name``, ``name_1``, ...

    Args:
        spec: the scene being built (modified in place).
        hm: the ground; world heights of the hfield's vertices equal ``hm.z`` [m].
        friction: sliding friction coefficient mu [-] of every contact with the terrain
            (default 0.7, T-RO's; torsional and rolling friction keep MuJoCo's defaults).
        base_thickness: [m] solid slab below the lowest point, so nothing falls through (the
            blocks reach down to the same depth).
        name: geom name (the hfield asset is ``name + "_hfield"``).
        rgba: geom colour.
        geoms: build the ground from ``hm.blocks`` (exact vertical edges) where it has them;
            a map without blocks gets the hfield whatever this says.

    The geom has ``contype=1, conaffinity=0``: it collides with geoms whose conaffinity is 1
    (the robot's), never with other static geoms. Its priority is one above every geom already in
    ``spec``: MuJoCo then takes a contact's friction (and condim) from the terrain alone, where
    for equal priorities it would take the larger of the two geoms' frictions. So a contact's mu
    is ``friction`` whatever the robot's geoms say. Box geoms get the same flags, priority and
    friction (:func:`terrain_geoms` finds them all in a compiled model).
    """
    priority = 1 + max((g.priority for g in spec.geoms), default=0)
    if geoms and hm.blocks is not None:
        _add_blocks(spec, hm, friction, base_thickness, name, rgba, priority)
        return
    z = hm.z
    ny, nx = z.shape
    z_lo = float(z.min())
    z_range = float(z.max()) - z_lo
    half_x = (nx - 1) * hm.resolution / 2
    half_y = (ny - 1) * hm.resolution / 2

    hfield = spec.add_hfield()
    hfield.name = f"{name}_hfield"
    hfield.nrow = ny
    hfield.ncol = nx
    hfield.size = [half_x, half_y, max(z_range, MIN_ELEVATION_RANGE), base_thickness]
    elevation = (z - z_lo) / z_range if z_range > 0 else np.zeros_like(z)
    hfield.userdata = elevation.astype(np.float32).ravel().tolist()

    geom = spec.worldbody.add_geom()
    geom.name = name
    geom.type = mujoco.mjtGeom.mjGEOM_HFIELD
    geom.hfieldname = hfield.name
    geom.pos = [hm.origin[0] + half_x, hm.origin[1] + half_y, z_lo]
    geom.contype = 1
    geom.conaffinity = 0
    geom.priority = priority
    geom.friction = [friction, geom.friction[1], geom.friction[2]]
    geom.rgba = list(rgba)


def _add_blocks(spec: mujoco.MjSpec, hm: HeightMap, friction: float, base_thickness: float,
                name: str, rgba: Sequence[float], priority: int) -> None:
    """``hm.blocks`` as static boxes from ``base_thickness`` below the lowest top (or grid
    node) up to each block's top, flagged like the hfield geom."""
    assert hm.blocks is not None
    bottom = min(float(hm.z.min()), *(b.top for b in hm.blocks)) - base_thickness
    for k, b in enumerate(hm.blocks):
        geom = spec.worldbody.add_geom()
        geom.name = name if k == 0 else f"{name}_{k}"
        geom.type = mujoco.mjtGeom.mjGEOM_BOX
        geom.size = [b.length / 2, b.width / 2, (b.top - bottom) / 2]
        geom.pos = [b.x, b.y, (b.top + bottom) / 2]
        geom.quat = [np.cos(b.yaw / 2), 0.0, 0.0, np.sin(b.yaw / 2)]
        geom.contype = 1
        geom.conaffinity = 0
        geom.priority = priority
        geom.friction = [friction, geom.friction[1], geom.friction[2]]
        geom.rgba = list(rgba)


def terrain_geoms(m: mujoco.MjModel, name: str = "terrain") -> frozenset[int]:
    """Ids of the terrain's geoms in ``m``: the one named ``name`` (the hfield, or the first
    block) and the blocks ``name_1``, ``name_2``, ... (empty when there is none)."""
    ids = set()
    for g in range(m.ngeom):
        n = mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_GEOM, g) or ""
        if n == name or (n.startswith(f"{name}_") and n[len(name) + 1:].isdigit()):
            ids.add(g)
    return frozenset(ids)
