"""The sweep parent's YAML on libyaml's C emitter (config.to_yaml, store.config_hash) writes the
same text as OmegaConf.to_yaml and yaml.safe_dump in pure Python: the same trial configs and the
same trial ids, for the first and the last grid point of every shipped sweep preset."""

from __future__ import annotations

import pytest
import yaml
from omegaconf import OmegaConf

from locoplan import paths
from locoplan.batch import store
from locoplan.batch.grid import expand_grid
from locoplan.config import ComposeCache, compose_config, to_yaml


def _preset_configs():
    cache = ComposeCache()
    for preset in sorted((paths.configs_dir() / "sweep").glob("*.yaml")):
        spec = OmegaConf.load(preset)
        points = expand_grid(list(spec.overrides)).points
        for point in (points[0], points[-1]):
            yield preset.stem, compose_config([*point.overrides, "seed=3"], cache=cache)


@pytest.mark.slow
def test_c_emitter_writes_omegaconfs_text_and_the_same_trial_ids():
    assert yaml.__with_libyaml__  # the wheels of PyYAML ship it: the fast path is the one tested
    n = 0
    for preset, cfg in _preset_configs():
        assert to_yaml(cfg) == OmegaConf.to_yaml(cfg, resolve=True), preset
        text = yaml.safe_dump(OmegaConf.to_container(cfg, resolve=True), sort_keys=True)
        assert store.config_hash(cfg, 3) == store.hashlib.sha1(
            f"{text}\nseed=3\n".encode()).hexdigest()[:store.HASH_LEN], preset
        n += 1
    assert n >= 40
