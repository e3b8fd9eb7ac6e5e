"""Terrain: height maps (generated or from files), their cost map, and their MuJoCo hfield.

Vocabulary: a :class:`HeightMap` is the ground (heights [m] on a grid); a :class:`CostMap` is what
the planner sees of it (0 safest, 1 worst); :func:`add_terrain` puts the same ground into a
MuJoCo scene (the grid as an hfield, or the generator's exact blocks as boxes).
:func:`build_heightmap` turns the ``terrain:`` config block into a HeightMap.
"""

from locoplan.terrain.build import GENERATORS, build_heightmap
from locoplan.terrain.costmap import CostMap, log_barrier
from locoplan.terrain.heightmap import HeightMap
from locoplan.terrain.picture import write_terrain_picture
from locoplan.terrain.scene import add_terrain

__all__ = [
    "GENERATORS",
    "CostMap",
    "HeightMap",
    "add_terrain",
    "build_heightmap",
    "log_barrier",
    "write_terrain_picture",
]
