"""The composition root of the terrain package: terrain config -> validated HeightMap."""

from __future__ import annotations

from collections.abc import Mapping
from types import MappingProxyType
from typing import Any

import numpy as np

from locoplan.errors import TerrainError
from locoplan.terrain import generators, paper_stones, stones
from locoplan.terrain import validate as v
from locoplan.terrain.heightmap import HeightMap
from locoplan.terrain.image import image

GENERATORS = MappingProxyType({
    "flat": generators.flat,
    "stepping_stones": stones.stepping_stones,
    "paper_stones": paper_stones.paper_stones,
    "gap": generators.gap,
    "stairs": generators.stairs,
    "pallet": generators.pallet,
    "ramp": generators.ramp,
    "step": generators.step,
    "hurdle": generators.hurdle,
})
"""Generator name (``terrain.name``) -> function(cfg, rng) -> HeightMap; plus ``image``."""


def _plain(cfg: Any) -> dict[str, Any]:
    """A plain dict of the terrain config (accepts a DictConfig or any mapping)."""
    try:
        from omegaconf import DictConfig, OmegaConf

        if isinstance(cfg, DictConfig):
            return OmegaConf.to_container(cfg, resolve=True)  # type: ignore[return-value]
    except ImportError:  # pragma: no cover - omegaconf is a dependency
        pass
    if not isinstance(cfg, Mapping):
        raise TerrainError("terrain",
                           f"expected a mapping of terrain keys, got {type(cfg).__name__}")
    return dict(cfg)


def build_heightmap(terrain_cfg: Any, rng: np.random.Generator,
                    explicit_keys: set[str] | None = None) -> HeightMap:
    """Build and validate the terrain described by ``terrain_cfg`` (the ``terrain:`` config block).

    Args:
        terrain_cfg: a DictConfig or mapping with ``name`` (a generator in :data:`GENERATORS` or
            ``image``) and that terrain's keys (see ``configs/terrain/<name>.yaml``).
        rng: the trial's random generator; the only source of random draws (stepping_stones
            and paper_stones use their own ``default_rng(terrain.seed)`` when ``terrain.seed`` is
            not null; paper_stones draws nothing when its jitters are 0).
        explicit_keys: terrain keys the user set on the command line (``"resolution"`` or
            ``"terrain.resolution"``); for ``image`` they beat the sidecar YAML. ``None``: the
            sidecar beats every config value.

    Returns:
        A HeightMap at least 1.2 x 0.8 m, with finite heights, whose start is on the map on solid
        ground (the four nominal feet too) and whose goal lies ahead of the start.

    Raises:
        TerrainError: naming the offending input and what was expected.
    """
    cfg = _plain(terrain_cfg)
    name = cfg.get("name")
    if name == "image":
        hm = image(cfg, rng, explicit_keys)
    elif isinstance(name, str) and name in GENERATORS:
        hm = GENERATORS[name](cfg, rng)
    else:
        raise TerrainError(f"terrain.name {name!r}", "expected one of "
                           f"{', '.join([*GENERATORS, 'image'])}")
    v.check_extent(hm.shape, hm.resolution, f"terrain '{hm.name}'")
    v.check_start_goal(hm)
    return hm
