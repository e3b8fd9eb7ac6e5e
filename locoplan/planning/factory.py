"""The composition root of the planners: cfg.planner.name -> a :class:`Planner` (registry)."""

from __future__ import annotations

from collections.abc import Callable, Mapping
from types import MappingProxyType

import numpy as np

from locoplan.control.params import ControllerParams
from locoplan.errors import ConfigError
from locoplan.planning.gait import Gait, gait_from_config
from locoplan.planning.protocol import Planner

PlannerConstructor = Callable[..., Planner]
"""``(cfg, robot, heightmap, costmap, gait, rng, controller) -> Planner``."""


def _nominal(cfg, robot, heightmap, costmap, gait: Gait, rng: np.random.Generator,
             controller: ControllerParams) -> Planner:
    from locoplan.planning.nominal import NominalParams, NominalPlanner

    return NominalPlanner(NominalParams.from_config(cfg.planner), robot, heightmap, costmap,
                          gait, rng)


def _coupled(cfg, robot, heightmap, costmap, gait: Gait, rng: np.random.Generator,
             controller: ControllerParams) -> Planner:
    from locoplan.planning.coupled import CoupledPlanner
    from locoplan.planning.params import CoupledParams

    # the planner group's values, checked here, before the scenario's first file is written
    params = CoupledParams.from_config(cfg.planner)
    return CoupledPlanner(params, robot, heightmap, costmap, gait, rng, controller=controller)


def _decoupled(cfg, robot, heightmap, costmap, gait: Gait, rng: np.random.Generator,
               controller: ControllerParams) -> Planner:
    from locoplan.planning.decoupled import DecoupledPlanner
    from locoplan.planning.params import CoupledParams

    # the planner group's values, checked here, before the scenario's first file is written
    params = CoupledParams.from_config(cfg.planner)
    return DecoupledPlanner(params, robot, heightmap, costmap, gait, rng, controller=controller)


PLANNERS: Mapping[str, PlannerConstructor] = MappingProxyType({
    "nominal": _nominal,
    "coupled": _coupled,
    "decoupled": _decoupled,
    "decoupled_v1": _decoupled,  # the same class, configs/planner/decoupled_v1.yaml's values
})
"""Planner name (``planner.name``) -> constructor(cfg, robot, heightmap, costmap, gait, rng,
controller): ``controller`` the checked controller parameters (the CMA-ES planners model the
executed swing and trunk attitude with them; checks.check_run_config builds them). Each
builds its planner's own checked parameters from ``cfg.planner`` (NominalParams, CoupledParams:
a bad value is a ConfigError naming planner.<key>) and passes those, not the config, to the
planner. The constructors import their module when called (the CMA-ES planners load the compiled
objective, which the nominal planner does not need)."""


def make_planner(cfg, robot, heightmap, costmap, rng: np.random.Generator,
                 controller: ControllerParams) -> Planner:
    """Build the planner named by cfg.planner.name (one of :data:`PLANNERS`); ``controller``:
    the run's controller parameters (:class:`~locoplan.scenario.Scenario` ``.controller``)."""
    name = str(cfg.planner.name)
    gait = gait_from_config(cfg.gait)
    if name not in PLANNERS:
        raise ConfigError(f"planner.name '{name}'", f"expected one of {', '.join(PLANNERS)}")
    return PLANNERS[name](cfg, robot, heightmap, costmap, gait, rng, controller)
