"""The HeightMap as a MuJoCo height field: the same ground the planner's cost map sees.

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
                rgba: Sequence[float] = (0.55, 0.5, 0.45, 1.0)) -> None:
    """Add ``hm`` to ``spec`` as an hfield asset and a static geom named ``name``.

    Args:
        spec: the scene being built (modified in place).
        hm: the ground; world heights of the hfield's vertices equal ``hm.z`` [m].
        friction: sliding friction coefficient mu [-] of every contact with the terrain
            (default 0.7, T-RO's; torsional and rolling friction keep MuJoCo's defaults).
        base_thickness: [m] solid slab below the lowest point, so nothing falls through.
        name: geom name (the hfield asset is ``name + "_hfield"``).
        rgba: geom colour.

    The geom has ``contype=1, conaffinity=0``: it collides with geoms whose conaffinity is 1
    (the robot's), never with other static geoms. Its priority is one above every geom already in
    ``spec``: MuJoCo then takes a contact's friction (and condim) from the terrain alone, where
    for equal priorities it would take the larger of the two geoms' frictions. So a contact's mu
    is ``friction`` whatever the robot's geoms say.
    """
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
    geom.priority = 1 + max((g.priority for g in spec.geoms if g is not geom), default=0)
    geom.friction = [friction, geom.friction[1], geom.friction[2]]
    geom.rgba = list(rgba)
