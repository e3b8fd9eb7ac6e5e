"""Where configs, terrains and robots are found, for an installed wheel and a source checkout.

Configs are searched, first match wins, in: every folder of ``$LOCOPLAN_CONFIG_DIR`` (separated
by ``os.pathsep``), then ``configs/`` in the working directory when it holds a config group
folder, then the configs shipped with locoplan. Relative terrain files are searched in the working
directory, then in ``terrains/`` there, then in the shipped ``terrains/``.
"""

from __future__ import annotations

import os
from pathlib import Path

from locoplan.errors import ConfigError

PACKAGE_DIR = Path(__file__).resolve().parent
CONFIG_DIR_ENV = "LOCOPLAN_CONFIG_DIR"
"""Environment variable: config folders searched before ./configs and the shipped configs."""


def _first_existing(*candidates: Path) -> Path:
    for c in candidates:
        if c.is_dir():
            return c
    return candidates[0]


def configs_dir() -> Path:
    """The shipped Hydra config directory: ``locoplan/configs`` in a wheel, ``configs/`` in a
    checkout."""
    return _first_existing(PACKAGE_DIR / "configs", PACKAGE_DIR.parent / "configs")


def _unique(paths: list[Path]) -> list[Path]:
    return list(dict.fromkeys(paths))


CONFIG_GROUPS = ("robot", "terrain", "gait", "planner", "controller", "errors", "sweep")
"""Folders that make a ./configs a locoplan one (the scenario's groups and sweep presets)."""


def config_dirs() -> list[Path]:
    """The config folders searched, in order: ``$LOCOPLAN_CONFIG_DIR``'s, ``./configs`` (when it
    holds one of the CONFIG_GROUPS folders), the shipped ones. Raises ConfigError when
    ``$LOCOPLAN_CONFIG_DIR`` names a folder that does not exist."""
    dirs: list[Path] = []
    for part in os.environ.get(CONFIG_DIR_ENV, "").split(os.pathsep):
        if not part.strip():
            continue
        p = Path(part).expanduser()
        if not p.is_dir():
            raise ConfigError(f"{CONFIG_DIR_ENV} '{part}'", "expected an existing folder of "
                              "configs (config groups such as terrain/, robot/)")
        dirs.append(p.resolve())
    local = Path.cwd() / "configs"
    if local.is_dir() and any((local / g).is_dir() for g in CONFIG_GROUPS):
        dirs.append(local.resolve())  # only a locoplan-shaped one: another tool's configs/
    dirs.append(configs_dir().resolve())
    return _unique(dirs)


def terrains_dir() -> Path:
    """The example terrain images: ``locoplan/terrains`` in a wheel, ``terrains/`` in a checkout."""
    return _first_existing(PACKAGE_DIR / "terrains", PACKAGE_DIR.parent / "terrains")


def terrain_search_dirs() -> list[Path]:
    """Where a relative ``terrain.path`` is looked for, in order: the working directory,
    ``./terrains``, the shipped terrains."""
    cwd = Path.cwd()
    return _unique([cwd, cwd / "terrains", terrains_dir().resolve()])


def robot_xml(name: str) -> Path:
    """The MJCF of a robot shipped with locoplan (``locoplan/robot/<name>.xml``)."""
    return PACKAGE_DIR / "robot" / f"{name}.xml"
