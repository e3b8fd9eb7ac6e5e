"""Compose a scenario config from ``configs/`` with Hydra overrides.

The only module that imports hydra. Returns a read-only ``DictConfig`` (struct mode: reading or
writing an unknown key raises). Every failure (unknown group option, unknown key, a value of the
wrong type, a seed that is not a non-negative integer) becomes a
:class:`~locoplan.errors.ConfigError` naming the override.

Configs are searched in the folders of :func:`locoplan.paths.config_dirs`, first match wins:
``$LOCOPLAN_CONFIG_DIR``, ``./configs``, then the configs shipped with locoplan.
"""

from __future__ import annotations

import copy
import functools
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any, cast

from omegaconf import DictConfig, ListConfig, OmegaConf, open_dict

from locoplan.errors import ConfigError
from locoplan.paths import CONFIG_DIR_ENV, config_dirs

SEED_KEYS = (("seed", False), ("terrain.seed", True))
"""Seed keys (key, may be null): each must be an integer >= 0 (numpy's seeds)."""

_ABSENT = object()


def _group_names(dirs: Sequence[Path]) -> set[str]:
    return {p.name for root in dirs for p in root.iterdir() if p.is_dir()}


def _initialize(dirs: Sequence[Path]) -> Any:
    """Hydra's ``initialize_config_dir`` for several folders searched in order, first match
    wins, for the primary ``config.yaml`` as for every group option. (Hydra's public
    ``hydra.searchpath`` appends folders after the primary config has been looked up, so a
    first folder without ``config.yaml`` would hide the others'.)"""
    from hydra import initialize_config_dir, version
    from hydra._internal.hydra import Hydra
    from hydra._internal.utils import create_config_search_path
    from hydra.core.config_search_path import SearchPathQuery
    from hydra.initialize import get_gh_backup

    class _InitializeConfigDirs(initialize_config_dir):
        def __init__(self) -> None:  # initialize_config_dir.__init__, with more folders
            self._gh_backup = get_gh_backup()
            version.setbase(None)
            csp = create_config_search_path(search_path_dir=str(dirs[0]))
            previous = "main"
            for i, d in enumerate(dirs[1:], 1):
                csp.append(f"locoplan-{i}", str(d), anchor=SearchPathQuery(previous, None))
                previous = f"locoplan-{i}"
            Hydra.create_main_hydra2(task_name="app", config_search_path=csp)

    return _InitializeConfigDirs()


def _compose_raw(overrides: Sequence[str], dirs: Sequence[Path],
                 hydra_config: bool = False) -> DictConfig:
    from hydra import compose
    from hydra.errors import HydraException
    from omegaconf.errors import OmegaConfBaseException

    try:
        with _initialize(dirs):
            return compose(config_name="config", overrides=list(overrides),
                           return_hydra_config=hydra_config)
    except (HydraException, OmegaConfBaseException) as exc:
        msg = " ".join(str(exc).split()).split(" Config search path")[0]
        if "Could not find" in msg or "Cannot find primary config" in msg:
            searched = ", ".join(map(str, dirs))
            msg += (f"; searched {searched} (a ./configs folder and ${CONFIG_DIR_ENV} are "
                    "searched first when they exist)")
        bad = _guess_offender(overrides, msg)
        raise ConfigError(bad, msg) from None


def _guess_offender(overrides: Sequence[str], msg: str) -> str:
    """The override a Hydra message is about: a quoted key or group/option named in it (the
    longest such key, so that ``terrain.gap_width`` wins over ``terrain``)."""
    def key(o: str) -> str:
        return o.split("=", 1)[0].lstrip("+~")

    def named(o: str) -> bool:
        k = key(o)
        option = o.split("=", 1)[1] if "=" in o else ""
        return bool(k) and (f"'{k}'" in msg or f"'{k}/{option}'" in msg)

    hits = [o for o in overrides if named(o)] or [o for o in overrides if key(o) and key(o) in msg]
    if hits:
        return f"override '{max(hits, key=lambda o: len(key(o)))}'"
    return "overrides " + " ".join(overrides) if overrides else "config"


def check_override_syntax(overrides: Sequence[str]) -> None:
    """ConfigError naming the first override Hydra's grammar cannot read; when its value holds a
    character Hydra reads only inside quotes (non-ASCII letters, spaces, ...), the message says
    to quote it (Hydra's own lexer error gives no hint)."""
    from hydra.core.override_parser.overrides_parser import OverridesParser
    from hydra.errors import HydraException

    parser = OverridesParser.create()
    for o in overrides:
        try:
            parser.parse_override(o)
        except HydraException as exc:
            msg = " ".join(str(exc).split()).split(" See https://")[0]
            raise ConfigError(f"override '{o}'", msg + _quote_hint(o)) from None


def _quote_hint(override: str) -> str:
    key, sep, value = override.partition("=")
    odd = sorted({c for c in value if not c.isascii() or c.isspace()})
    if not sep or not odd or value[:1] in "'\"":
        return ""
    shown = ", ".join(repr(c) for c in odd[:3])
    return (f"; Hydra reads {shown} only in a quoted value: write '{key}=\"{value}\"' (the single "
            "quotes keep the double quotes from the shell)")


def _check_keys_exist(base: DictConfig, choices: Mapping[str, Any],
                      value_ov: Sequence[str]) -> None:
    """Every ``key=value`` override must name a key of the composed config (``+key`` adds one):
    the error names the override and the config node that lacks the key."""
    for o in value_ov:
        if o.startswith(("+", "~")):
            continue
        parts = o.split("=", 1)[0].split(".")
        node: Any = base
        for i, part in enumerate(parts):
            if not isinstance(node, DictConfig):
                break  # a list or a value: Hydra's own message says what is wrong
            if part not in node:
                parent = ".".join(parts[:i])
                if not parent:
                    where = "the config has no top-level key"
                elif parent in choices and choices[parent] is not None:
                    where = f"{parent} '{choices[parent]}' has no key"
                else:
                    where = f"{parent} has no key"
                keys = [str(k) for k in node]
                listed = ", ".join(keys[:15]) + (", ..." if len(keys) > 15 else "")
                raise ConfigError(f"override '{o}'", f"{where} '{part}' (its keys: {listed})")
            node = node[part]


def _check_seeds(cfg: DictConfig, overrides: Sequence[str]) -> None:
    for key, nullable in SEED_KEYS:
        value = OmegaConf.select(cfg, key, default=_ABSENT)
        if value is _ABSENT or (value is None and nullable):
            continue
        if isinstance(value, bool) or not isinstance(value, int) or value < 0:
            given = [o for o in overrides if o.split("=", 1)[0].lstrip("+~") == key]
            what = f"override '{given[-1]}'" if given else key
            raise ConfigError(what, f"expected a seed: an integer >= 0"
                              f"{' or null' if nullable else ''}, got {value!r}")


def _kind(v: Any) -> str:
    if isinstance(v, bool):
        return "bool"
    if isinstance(v, (int, float)):
        return "number"
    if isinstance(v, str):
        return "string"
    if isinstance(v, (list, tuple, ListConfig)):
        return "list"
    if isinstance(v, (dict, DictConfig)):
        return "mapping"
    return "null" if v is None else type(v).__name__


class ComposeCache:
    """Hydra's composition of each distinct set of config-group overrides (``terrain=...``,
    ``robot=...``), for :func:`compose_config` calls that share one (a sweep's grid points):
    a point whose overrides differ from another's in values only (``planner.x=1``) costs no
    Hydra composition (compose_config applies the values to a copy of the group composition,
    as Hydra applies them). Valid while the config files do not change (one sweep's
    planning); ``check_files=True`` makes it valid across edits too: the key then holds a
    digest of every config file's path and contents (about 2 ms for the shipped configs),
    and :func:`compose_config` keeps one such cache for the calls given none (a process that
    composes many configs, as the tests do, pays for each group composition once)."""

    def __init__(self, check_files: bool = False) -> None:
        self._bases: dict[tuple[Any, ...], tuple[DictConfig, dict[str, Any]]] = {}
        self.check_files = check_files

    def base(self, group_ov: Sequence[str], dirs: Sequence[Path]) -> tuple[DictConfig, dict]:
        key: tuple[Any, ...] = (tuple(group_ov), tuple(str(d) for d in dirs))
        if self.check_files:
            key += (_files_signature(dirs),)
        if key not in self._bases:
            if self.check_files and len(self._bases) >= _MAX_BASES:
                self._bases.clear()  # a bound on a long-lived process's memory
            self._bases[key] = _compose_base(group_ov, dirs)
        return self._bases[key]


_MAX_BASES = 256
"""Group compositions the process-wide cache keeps before it starts again (each ~50 kB)."""


def _files_signature(dirs: Sequence[Path]) -> str:
    """A digest of every config file (``*.yaml``, what Hydra reads) below the config folders:
    names and contents (a modification time can stay the same over two quick edits)."""
    import hashlib

    h = hashlib.blake2b(digest_size=16)
    for root in dirs:
        for p in sorted(root.rglob("*.yaml")):
            try:
                data = p.read_bytes() if p.is_file() else None
            except OSError:  # removed meanwhile, or unreadable: Hydra will say so
                data = None
            if data is not None:
                h.update(str(p).encode() + b"\0" + len(data).to_bytes(8, "little") + data)
    return h.hexdigest()


_PROCESS_CACHE = ComposeCache(check_files=True)


def _compose_base(group_ov: Sequence[str], dirs: Sequence[Path]) -> tuple[DictConfig, dict]:
    """The composition of the group overrides alone (no values applied, unresolved, no hydra
    node) and Hydra's group choices."""
    base = _compose_raw(group_ov, dirs, hydra_config=True)
    choices = dict(base.hydra.runtime.choices)
    with open_dict(base):
        del base["hydra"]
    return base, choices


def _apply_values(base: DictConfig, value_ov: Sequence[str]) -> DictConfig | None:
    """``base`` (a group composition) with the value overrides applied by Hydra's own parser
    and merge, as its compose applies them after the defaults; None if that raises (the
    caller then composes with Hydra, whose error is the one to report)."""
    from hydra._internal.config_loader_impl import ConfigLoaderImpl
    from hydra.core.override_parser.overrides_parser import OverridesParser

    if any(c in o.split("=", 1)[0] for o in value_ov for c in "/@"):
        return None  # a nested group or a package: Hydra's defaults list decides what it is
    try:
        parsed = OverridesParser.create().parse_overrides(overrides=list(value_ov))
        if any(o.is_sweep_override() for o in parsed):
            return None  # Hydra refuses those in a single composition
        cfg = copy.deepcopy(base)  # its flags (struct, as Hydra sets it) included
        ConfigLoaderImpl._apply_overrides_to_config(parsed, cfg)
    except Exception:  # noqa: BLE001 -- see the docstring
        return None
    return cfg


NULLABLE_LISTS = frozenset({"planner.hole_region"})
"""Keys whose default is a list and which null switches off (an override may set them to null;
a null where a list is required elsewhere is refused here, before a trial can trip on it)."""


def compose_config(overrides: Sequence[str] = (), *, terrain_file: bool = True,
                   cache: ComposeCache | None = None) -> DictConfig:
    """Compose ``configs/config.yaml`` with Hydra overrides such as ``terrain=flat seed=3``.

    Values keep the type of their default: ``gait.velocity=fast`` is rejected because the default
    is a number. The result is read-only. For an image terrain, ``terrain.path`` is resolved to
    the file and its sidecar merged; ``terrain_file=False`` skips that (a sweep's base config,
    whose ``terrain.path`` is swept, has no file yet). ``cache``: reuse the Hydra compositions
    of the config-group overrides across calls (:class:`ComposeCache`; the same config);
    without one, a process-wide cache that checks the config files is used.
    """
    overrides = [str(o) for o in overrides]
    for o in overrides:
        if "=" not in o:
            raise ConfigError(f"override '{o}'", "expected key=value (e.g. terrain=flat seed=3)")
    check_override_syntax(overrides)
    dirs = config_dirs()
    groups = _group_names(dirs)
    group_ov = [o for o in overrides if o.split("=", 1)[0].lstrip("+~") in groups]
    value_ov = [o for o in overrides if o not in group_ov]
    base, choices = (cache if cache is not None else _PROCESS_CACHE).base(group_ov, dirs)
    _check_keys_exist(base, choices, value_ov)
    # the group composition with the values applied: one Hydra composition, not a second one
    # of all the overrides (which gives the same config; it remains for what _apply_values
    # leaves to Hydra, and for Hydra's own error messages)
    cfg = _apply_values(base, value_ov)
    if cfg is None:
        cfg = _compose_raw(overrides, dirs)
    for o in value_ov:
        key = o.split("=", 1)[0].lstrip("+~")
        old = OmegaConf.select(base, key, default=None)
        new = OmegaConf.select(cfg, key, default=None)
        if old is None or o.startswith(("+", "~")):
            continue
        ko, kn = _kind(old), _kind(new)
        if ko != kn and not (kn == "null" and (ko == "number" or key in NULLABLE_LISTS)):
            raise ConfigError(f"override '{o}'", f"expected a {ko} like the default {old!r}")
    OmegaConf.resolve(cfg)
    _check_seeds(cfg, overrides)
    if terrain_file:
        _merge_terrain_sidecar(cfg, {o.split("=", 1)[0].lstrip("+~") for o in value_ov})
    OmegaConf.set_readonly(cfg, True)
    OmegaConf.set_struct(cfg, True)
    return cfg


def _merge_terrain_sidecar(cfg: DictConfig, override_keys: set[str]) -> None:
    """For image terrains, fold the image's YAML sidecar into cfg.terrain (command-line
    overrides win over the sidecar, the sidecar over configs/terrain/image.yaml), so that the
    resolved config written beside every result holds the values actually used."""
    if str(cfg.terrain.get("name", "")) != "image":
        return
    from locoplan.terrain.image import merge_keys, read_sidecar, resolve_path

    # cfg.terrain is a DictConfig with str keys: its container is such a dict
    terrain = cast(dict[str, Any], OmegaConf.to_container(cfg.terrain, resolve=True))
    path = resolve_path(terrain.get("path"))
    merged = merge_keys(terrain, read_sidecar(path), override_keys)
    merged["path"] = str(path)
    with open_dict(cfg):
        cfg.terrain = OmegaConf.create(merged)


def with_values(cfg: DictConfig, **dotted: Any) -> DictConfig:
    """A read-only copy of ``cfg`` (resolved) with some dotted keys replaced (keys must exist).
    A deep copy when ``cfg`` holds no interpolation (what compose_config returns): about half
    the time of re-creating the config from its container, which a sweep did for every seed."""
    if _has_interpolation(cfg):
        out = OmegaConf.create(OmegaConf.to_container(cfg, resolve=True))
    else:
        out = copy.deepcopy(cfg)
    assert isinstance(out, DictConfig)  # created from a DictConfig's container
    OmegaConf.set_readonly(out, False)
    OmegaConf.set_struct(out, True)
    for k, v in dotted.items():
        OmegaConf.update(out, k, v, merge=False)
    OmegaConf.set_readonly(out, True)
    return out


def _has_interpolation(node: Any) -> bool:
    if isinstance(node, DictConfig):
        # omegaconf annotates the key as int | str; it takes any DictConfig key
        return any(OmegaConf.is_interpolation(node, k)  # type: ignore[arg-type]
                   or _has_interpolation(node._get_node(k)) for k in node)
    if isinstance(node, ListConfig):
        return any(OmegaConf.is_interpolation(node, i) or _has_interpolation(node._get_node(i))
                   for i in range(len(node)))
    return False


def to_yaml(cfg: DictConfig) -> str:
    """OmegaConf.to_yaml(cfg, resolve=True), on libyaml's C emitter where PyYAML has it
    (:func:`_yaml_dumper`)."""
    import yaml

    container = OmegaConf.to_container(cfg, resolve=True, enum_to_str=True)
    return yaml.dump(container, default_flow_style=False, allow_unicode=True, sort_keys=False,
                     Dumper=_yaml_dumper())


@functools.cache
def _yaml_dumper() -> Any:
    """OmegaConf.to_yaml's dumper (omegaconf._utils.get_omega_conf_dumper: a string that would
    read as a bool or a number is quoted) on libyaml's C emitter where PyYAML has it: the same
    text (tests/test_yaml_speed.py checks every sweep preset's configs), in about a third of the
    time (a sweep's parent writes every trial's config: 40 ms a trial in pure Python, issue 12);
    else OmegaConf's own dumper."""
    import yaml
    from omegaconf._utils import get_omega_conf_dumper

    base = get_omega_conf_dumper()
    if not getattr(yaml, "__with_libyaml__", False):
        return base

    class CDumper(yaml.CDumper):
        pass

    CDumper.yaml_representers = dict(base.yaml_representers)
    CDumper.yaml_multi_representers = dict(base.yaml_multi_representers)
    return CDumper


@functools.cache
def _yaml_loader() -> Any:
    """OmegaConf.load's YAML loader (omegaconf._utils.get_yaml_loader: its float resolver, no
    timestamps, duplicate keys refused) on libyaml's C parser where PyYAML has it: the same
    values, parsed in about a sixth of the time (a sweep's worker reads its trial's config,
    issue 12); else OmegaConf's own loader."""
    import yaml
    from omegaconf._utils import get_yaml_loader

    base = get_yaml_loader()
    if not getattr(yaml, "__with_libyaml__", False):
        return base

    class CLoader(yaml.CSafeLoader):
        def construct_mapping(self, node: Any, deep: bool = False) -> Any:
            keys = set()  # as OmegaConf's loader: a duplicate key is an error
            for key_node, _ in node.value:
                if key_node.tag != yaml.resolver.BaseResolver.DEFAULT_SCALAR_TAG:
                    continue
                if key_node.value in keys:
                    raise yaml.constructor.ConstructorError(
                        "while constructing a mapping", node.start_mark,
                        f"found duplicate key {key_node.value}", key_node.start_mark)
                keys.add(key_node.value)
            return super().construct_mapping(node, deep=deep)

    CLoader.yaml_implicit_resolvers = copy.deepcopy(base.yaml_implicit_resolvers)
    CLoader.yaml_constructors = dict(base.yaml_constructors)
    return CLoader


def load_yaml(path: str) -> DictConfig:
    """Read a resolved config written by :func:`to_yaml` (read-only): OmegaConf.load's
    result, its YAML parsed by :func:`_yaml_loader`."""
    import os

    import yaml

    with open(os.path.abspath(path), encoding="utf-8") as f:
        obj = yaml.load(f, Loader=_yaml_loader())
    if obj is not None and not isinstance(obj, (list, dict, str)):  # as OmegaConf.load
        raise ConfigError(path, "expected a YAML mapping (a config written by locoplan)")
    cfg = OmegaConf.create(obj) if obj is not None else OmegaConf.create()
    if not isinstance(cfg, DictConfig):
        raise ConfigError(path, "expected a YAML mapping (a config written by locoplan)")
    OmegaConf.set_readonly(cfg, True)
    OmegaConf.set_struct(cfg, True)
    return cfg
