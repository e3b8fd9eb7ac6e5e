"""The run's own numbers checked before a trial is built: the simulator's and the controller's
config values that pass the type check but cannot run (issue 11: ``sim.dt=0`` was a
ZeroDivisionError, a 300 Hz control rate silently ran at 333 Hz, a negative gain or friction ran
and exited 0). Each fault is a one-line ConfigError naming the key and what was expected."""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Any

from locoplan.errors import ConfigError

if TYPE_CHECKING:
    from locoplan.control.params import ControllerParams
    from locoplan.sim.mujoco_sim import SimParams


def number(cfg: Any, key: str) -> float:
    """``cfg``'s value at the dotted ``key`` as a float; a ConfigError naming the key unless it
    is a finite number."""
    from omegaconf import OmegaConf

    v = OmegaConf.select(cfg, key)
    if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
        raise ConfigError(key, f"expected a finite number, got {v!r}")
    return float(v)


def positive(cfg: Any, key: str, unit: str = "") -> float:
    """:func:`number`, and > 0."""
    v = number(cfg, key)
    if v <= 0:
        raise ConfigError(f"{key} {v:g}", f"expected a positive number{unit}")
    return v


def non_negative(cfg: Any, key: str, unit: str = "") -> float:
    """:func:`number`, and >= 0."""
    v = number(cfg, key)
    if v < 0:
        raise ConfigError(f"{key} {v:g}", f"expected a number >= 0{unit}")
    return v


def check_run_config(cfg: Any) -> tuple[SimParams, ControllerParams]:
    """Raise a ConfigError for a sim.* or controller.* value no trial can run with; the
    simulator's and the controller's parameters, checked (:meth:`SimParams.from_config`,
    :meth:`ControllerParams.from_config`)."""
    from locoplan.control.params import ControllerParams
    from locoplan.sim.mujoco_sim import SimParams

    sim = SimParams.from_config(cfg)
    return sim, ControllerParams.from_config(cfg, sim.dt)
