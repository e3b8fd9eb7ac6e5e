"""What a sweep's parent builds once and reuses across grid points: the Hydra composition of
each distinct set of config-group overrides (config.ComposeCache) and each distinct terrain,
robot and cost map during validation (Scenario's ``parts``). Reuse must never change a trial:
the configs, trial ids and scenarios are compared with those built without it."""

from __future__ import annotations

import numpy as np
import pytest
from omegaconf import OmegaConf

from locoplan import config
from locoplan.batch.grid import expand_grid
from locoplan.batch.sweep import plan_trials
from locoplan.config import ComposeCache, compose_config, to_yaml
from locoplan.errors import LocoplanError
from locoplan.experiment.sweep import TRIALS
from locoplan.experiment.trial import Scenario, validate_config

OVERRIDES = [
    [],
    ["terrain=flat", "sim.max_time=3.0"],
    ["terrain=flat", "planner.stability_margin=0.02", "seed=3"],
    ["terrain=stairs", "planner=decoupled", "gait.velocity=0.2"],
    ["terrain=gap", "terrain.seed=5", "sim.max_time=1e-3", "sim.max_time=4"],
    ["terrain=flat", "+extra.key=1", "controller.friction=null"],
    ["errors=none", "terrain.start=[0.5,0.1]"],
    ["+planner@extra=coupled", "++sim.newkey=3", "++sim.dt=0.002"],
]
BAD = [["sim.nokey=1"], ["gait.velocity=fast"], ["seed=-1"], ["terrain=nosuch"],
       ["sim.max_time=[1,"], ["terrain=flat", "~sim.nokey"], ["sim.max_time=1,2"]]


def _composed(ov, **kw):
    try:
        cfg = compose_config(ov, **kw)
    except LocoplanError as exc:
        return ("error", type(exc).__name__, str(exc))
    return (to_yaml(cfg), OmegaConf.is_readonly(cfg), OmegaConf.is_struct(cfg))


@pytest.fixture
def by_hydra(monkeypatch):
    """compose_config with every override composed by Hydra (the values too), as it was."""
    def compose(ov):
        with monkeypatch.context() as m:
            m.setattr(config, "_apply_values", lambda base, value_ov: None)
            return _composed(ov)
    return compose


@pytest.mark.slow  # composes every grid point twice, ~16 s
def test_a_composition_is_the_one_hydra_composes_and_fails_alike(by_hydra):
    cache = ComposeCache()
    for ov in OVERRIDES + BAD + OVERRIDES:  # the second round from the cache's compositions
        assert _composed(ov, cache=cache) == _composed(ov) == by_hydra(ov), ov
    assert _composed(BAD[0])[0] == "error"


@pytest.mark.slow
def test_a_cached_composition_is_a_copy_later_overrides_do_not_reach():
    cache = ComposeCache()
    a = compose_config(["terrain=flat", "sim.max_time=2"], cache=cache)
    b = compose_config(["terrain=flat", "sim.max_time=5"], cache=cache)
    c = compose_config(["terrain=flat"], cache=cache)
    assert (a.sim.max_time, b.sim.max_time) == (2, 5)
    assert c.sim.max_time == compose_config(["terrain=flat"]).sim.max_time


@pytest.mark.slow  # plans a grid twice, ~5 s per case
@pytest.mark.parametrize("validate", [None, validate_config])
def test_a_grid_plans_the_same_trials_with_and_without_the_caches(validate, monkeypatch):
    grid = expand_grid(["terrain=flat,stepping_stones", "planner.stability_margin=0.05,0.1",
                        "sim.max_time=2"])
    with monkeypatch.context() as m:  # every composition Hydra's, no cache, no shared parts
        m.setattr(config, "_apply_values", lambda base, value_ov: None)
        fresh = plan_trials(grid, 3, compose=compose_config, validate=None, trials=TRIALS)
    cached = plan_trials(grid, 3, validate=validate, trials=TRIALS)
    assert len(fresh) == 12
    assert [(t.trial_id, t.dirname, t.config_yaml, t.point, t.labels) for t in cached] == [
        (t.trial_id, t.dirname, t.config_yaml, t.point, t.labels) for t in fresh]


@pytest.mark.slow
def test_validation_builds_each_distinct_terrain_once_and_shares_no_map_between_two():
    parts: dict = {}
    flat = compose_config(["terrain=flat"])
    stones0 = compose_config(["terrain=stepping_stones", "seed=0"])
    stones1 = compose_config(["terrain=stepping_stones", "seed=1"])  # drawn from the trial rng
    stones0_margin = compose_config(["terrain=stepping_stones", "seed=0",
                                     "planner.stability_margin=0.05"])
    heavy = compose_config(["terrain=flat", "robot.torque_limit=20"])
    scs = [Scenario(c, parts) for c in (flat, stones0, stones1, stones0_margin, heavy)]
    terrains = [k for k in parts if k[0] == "terrain"]
    assert len(terrains) == 3  # flat, stones with seed 0, stones with seed 1
    assert len([k for k in parts if k[0] == "robot"]) == 2
    assert len([k for k in parts if k[0] == "costmap"]) == 4  # the heavier robot's own
    f, s0, s1, s0m, h = scs
    assert s0m.heightmap is s0.heightmap and s0m.costmap is s0.costmap  # a planner value only
    assert h.heightmap is f.heightmap and h.robot is not f.robot
    maps = [f.heightmap, s0.heightmap, s1.heightmap]
    assert len({id(m) for m in maps}) == 3
    assert not np.array_equal(s0.heightmap.z, s1.heightmap.z)
    assert not np.array_equal(f.heightmap.z, s0.heightmap.z)
    validate_config(stones0, parts)
    assert len([k for k in parts if k[0] == "terrain"]) == 3


@pytest.mark.parametrize("overrides", [["terrain=stepping_stones", "seed=4"], ["terrain=gap"]])
def test_a_scenario_from_shared_parts_is_the_scenario_built_alone(overrides):
    cfg = compose_config(overrides)
    parts: dict = {}
    Scenario(cfg, parts)  # primes parts
    shared, alone = Scenario(cfg, parts), Scenario(cfg)
    assert np.array_equal(shared.heightmap.z, alone.heightmap.z)
    for name, value in vars(alone.costmap).items():
        if isinstance(value, np.ndarray):
            assert np.array_equal(getattr(shared.costmap, name), value), name
    # the generator is where the terrain's draws left it: the planner draws the same numbers
    assert shared.rng.bit_generator.state == alone.rng.bit_generator.state
    assert np.array_equal(shared.rng.random(8), alone.rng.random(8))


@pytest.mark.slow
def test_the_seeds_a_sweep_derives_are_the_configs_composed_with_those_seeds():
    grid = expand_grid(["terrain=flat", "sim.max_time=2"])
    planned = plan_trials(grid, 4)  # seeds 2 and 3 derived from seed 0's config
    for t in planned:
        s = t.point["seed"]
        assert t.config_yaml == to_yaml(compose_config(["terrain=flat", "sim.max_time=2",
                                                        f"seed={s}"]))


@pytest.mark.slow
def test_a_nested_group_override_composes_as_hydra_composes_it(tmp_path, monkeypatch, by_hydra):
    root = tmp_path / "configs"
    (root / "terrain" / "extras").mkdir(parents=True)
    (root / "config.yaml").write_text("defaults:\n  - terrain: flat\n  - _self_\nseed: 0\n")
    (root / "terrain" / "flat.yaml").write_text("name: flat\nwidth: 0.0\n")
    (root / "terrain" / "extras" / "bump.yaml").write_text("height: 0.05\n")
    monkeypatch.setattr("locoplan.config.config_dirs", lambda: [root])
    cache = ComposeCache()
    for ov in (["+terrain/extras=bump"], ["+terrain/extras=bump", "terrain.width=0.2"]):
        assert _composed(ov, cache=cache) == _composed(ov) == by_hydra(ov), ov
    assert "bump" not in _composed(["+terrain/extras=bump"], cache=cache)[0]  # a group, added
