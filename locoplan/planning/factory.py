"""The composition root of the planners: cfg.planner.name -> a planner with plan(state)."""

from __future__ import annotations

import numpy as np

from locoplan.errors import ConfigError
from locoplan.planning.gait import gait_from_config


def make_planner(cfg, robot, heightmap, costmap, rng: np.random.Generator):
    """Build the planner named by cfg.planner.name (nominal, coupled, decoupled)."""
    name = str(cfg.planner.name)
    gait = gait_from_config(cfg.gait)
    if name == "nominal":
        from locoplan.planning.nominal import NominalPlanner

        return NominalPlanner(cfg, robot, heightmap, costmap, gait, rng)
    if name == "coupled":
        from locoplan.planning.coupled import CoupledPlanner

        return CoupledPlanner(cfg, robot, heightmap, costmap, gait, rng)
    if name in ("decoupled", "decoupled_v1"):
        from locoplan.planning.decoupled import DecoupledPlanner

        return DecoupledPlanner(cfg, robot, heightmap, costmap, gait, rng)
    raise ConfigError(f"planner.name '{name}'", "expected nominal, coupled, decoupled or decoupled_v1")
