"""The composition root of a run: config -> the validated parts every mode runs on.

:class:`Scenario` is built by ``locoplan plan`` (trial and ``--no-sim``), the sweep's validation
and trials (experiment/trial.py), the kinematic rollout and the bench (planning/rollout.py,
locoplan/bench.py) and the video (sim/video.py): one place builds the run config's checks, the
terrain (with the config's seed), the robot, the cost map, the perceived map, the gait, the
planner and the error models, in that order of draws from one seeded generator.
"""

from __future__ import annotations

import numpy as np
from omegaconf import OmegaConf

from locoplan.checks import check_run_config
from locoplan.config import to_yaml
from locoplan.perturb.map import PerceivedMap, map_errors
from locoplan.perturb.world import ErrorParams, control_period
from locoplan.planning.factory import make_planner
from locoplan.planning.gait import gait_from_config
from locoplan.robot.model import load_robot
from locoplan.terrain import CostMap, build_heightmap


def _key(*nodes) -> str:
    return "\n---\n".join(to_yaml(n) if OmegaConf.is_config(n) else repr(n) for n in nodes)


def _shared(parts: dict | None, key, build):
    """``build()``, or what it returned for ``key`` before when ``parts`` holds it (``key`` is
    None when there are no parts: a trial's own scenario pays nothing for it)."""
    if parts is None:
        return build()
    if key not in parts:
        parts[key] = build()
    return parts[key]


class Scenario:
    """Everything a run needs, built (and so validated) before any simulation or rollout
    starts: ``sim`` and ``controller`` (the simulator's and the controller's parameters:
    :class:`~locoplan.sim.mujoco_sim.SimParams`,
    :class:`~locoplan.control.params.ControllerParams`), ``robot``, ``heightmap`` and
    ``costmap`` (the truth), ``map`` (what the planner sees:
    :class:`~locoplan.perturb.map.PerceivedMap`), ``gait``, ``planner``, ``errors`` and
    ``rng`` (the generator after the terrain's and the planner's construction draws).

    ``parts``: a dict in which the terrain's height map, the robot model and the cost map are
    kept under keys made of every config value they are built from (terrain and seed; robot;
    both and costmap), so that scenarios sharing them build them once. The generator's state
    after the terrain's draws is kept with the map, so the rest of the scenario (the planner's
    draws) is the same either way. The kept objects are shared: what uses ``parts`` must not
    change them (validation only builds and discards).
    """

    def __init__(self, cfg, parts: dict | None = None) -> None:
        # the simulator's and the controller's parameters, checked
        self.sim, self.controller = check_run_config(cfg)
        self.cfg = cfg
        self.rng = np.random.default_rng(int(cfg.seed))

        def terrain():
            # compose_config already folded any sidecar into cfg.terrain: every key is final.
            hm = build_heightmap(cfg.terrain, self.rng, set(cfg.terrain.keys()))
            return hm, self.rng.bit_generator.state

        keys: tuple[tuple[str, ...] | None, ...] = (None, None, None)
        if parts is not None:  # each config serialised once
            terrain_key, robot_key = _key(cfg.terrain, int(cfg.seed)), _key(cfg.robot)
            keys = (("terrain", terrain_key), ("robot", robot_key),
                    ("costmap", terrain_key, robot_key, _key(cfg.costmap)))
        self.heightmap, state = _shared(parts, keys[0], terrain)
        self.rng.bit_generator.state = state
        self.robot = _shared(parts, keys[1], lambda: load_robot(cfg.robot))
        self.costmap = _shared(
            parts, keys[2], lambda: CostMap(self.heightmap, cfg.costmap, self.robot.foot_radius))
        # what the planner sees: the true maps themselves unless errors.map is on
        self.map = PerceivedMap(self.heightmap, self.costmap, map_errors(cfg), cfg.costmap,
                                self.robot.foot_radius, int(cfg.seed))
        self.gait = gait_from_config(cfg.gait)
        self.planner = make_planner(cfg, self.robot, self.map.heightmap, self.map.costmap,
                                    self.rng, self.controller)
        self.errors = ErrorParams.from_config(cfg, control_period(self.sim, self.controller))

