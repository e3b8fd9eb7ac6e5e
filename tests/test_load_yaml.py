"""config.load_yaml parses with libyaml's C parser (issue 12: a sweep's worker reads its trial's
config): it must read every file as OmegaConf.load does, value for value and type for type."""

from __future__ import annotations

from pathlib import Path

import pytest
from omegaconf import DictConfig, OmegaConf

from locoplan.config import compose_config, load_yaml, to_yaml
from locoplan.errors import ConfigError
from locoplan.paths import config_dirs


def _typed(x):
    """A container with every scalar's type next to it (1 and 1.0 and '1' differ)."""
    if isinstance(x, dict):
        return {k: _typed(v) for k, v in x.items()}
    if isinstance(x, list):
        return [_typed(v) for v in x]
    return (type(x).__name__, x)


def _same(path: Path) -> None:
    ref = OmegaConf.to_container(OmegaConf.load(path))
    got = load_yaml(str(path))
    assert _typed(OmegaConf.to_container(got)) == _typed(ref)
    assert OmegaConf.is_readonly(got) and OmegaConf.is_struct(got)


@pytest.mark.slow
def test_every_shipped_config_file_reads_as_omegaconf_reads_it():
    files = [p for d in config_dirs() for p in sorted(Path(d).rglob("*.yaml"))]
    assert len(files) > 10
    for p in files:
        if isinstance(OmegaConf.load(p), DictConfig):
            _same(p)


@pytest.mark.parametrize("overrides", [[], ["terrain=stairs", "seed=3"],
                                       ["planner=decoupled", "errors.map.noise_std=0.02"]])
@pytest.mark.slow
def test_a_composed_config_reads_back_as_omegaconf_reads_it(tmp_path, overrides):
    path = tmp_path / "config.yaml"
    path.write_text(to_yaml(compose_config(overrides)), encoding="utf-8")
    _same(path)


def test_tricky_scalars_read_as_omegaconf_reads_them(tmp_path):
    path = tmp_path / "c.yaml"
    path.write_text("a: 1e-3\nb: 1.0e-3\nc: .5\nd: 2001-12-14\ne: .inf\nf: -.nan\ng: 0x1f\n"
                    "h: 'x: y'\ni: ~\nj: [1, 1.5, '2', yes, 'on']\nk: {l: 1_000}\nm: 12:30:00\n",
                    encoding="utf-8")
    ref = OmegaConf.to_container(OmegaConf.load(path))
    got = OmegaConf.to_container(load_yaml(str(path)))
    assert repr(_typed(got)) == repr(_typed(ref))  # repr: nan == nan


def test_a_duplicate_key_or_a_non_mapping_is_refused(tmp_path):
    dup = tmp_path / "dup.yaml"
    dup.write_text("a: 1\na: 2\n", encoding="utf-8")
    with pytest.raises(Exception, match="found duplicate key a"):
        OmegaConf.load(dup)
    with pytest.raises(Exception, match="found duplicate key a"):
        load_yaml(str(dup))
    for text in ("- 1\n- 2\n", "5\n"):
        p = tmp_path / "x.yaml"
        p.write_text(text, encoding="utf-8")
        with pytest.raises(ConfigError, match="expected a YAML mapping"):
            load_yaml(str(p))
