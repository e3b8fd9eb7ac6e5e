"""The run's own numbers checked before a trial is built: the simulator's and the controller's
config values that pass the type check but cannot run (issue 11: ``sim.dt=0`` was a
ZeroDivisionError, a 300 Hz control rate silently ran at 333 Hz, a negative gain or friction ran
and exited 0). Each fault is a one-line ConfigError naming the key and what was expected."""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Any

from locoplan.errors import ConfigError

if TYPE_CHECKING:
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


def _gains(cfg: Any, key: str, n: int | None) -> None:
    """A gain: a number >= 0, or (n given) a list of n numbers >= 0 (x, y, z)."""
    from omegaconf import ListConfig, OmegaConf

    v = OmegaConf.select(cfg, key)
    if n is None:
        non_negative(cfg, key)
        return
    ok = isinstance(v, (list, tuple, ListConfig)) and len(v) == n and all(
        not isinstance(x, bool) and isinstance(x, (int, float)) and math.isfinite(x) and x >= 0
        for x in v)
    if not ok:
        raise ConfigError(f"{key} {list(v) if isinstance(v, ListConfig) else v!r}",
                          f"expected a list of {n} numbers >= 0 (x, y, z)")


def check_run_config(cfg: Any) -> SimParams:
    """Raise a ConfigError for a sim.* or controller.* value no trial can run with; the
    simulator's parameters (sim.*, checked: :meth:`SimParams.from_config`)."""
    from locoplan.sim.mujoco_sim import SimParams

    sim = SimParams.from_config(cfg)
    dt = sim.dt
    if cfg.controller.friction is not None:
        positive(cfg, "controller.friction")
    rate = positive(cfg, "controller.rate", " [Hz]")
    steps = 1.0 / (rate * dt)
    if steps < 1 - 1e-9 or abs(steps - round(steps)) > 1e-6 * steps:
        rates = ", ".join(f"{1.0 / (k * dt):g}" for k in (1, 2, 4, 5, 8, 10) if k * dt <= 1)
        raise ConfigError(f"controller.rate {rate:g}", "expected a rate whose period is a whole "
                          f"number of sim.dt = {dt:g} s steps (e.g. {rates} Hz)")
    for key in ("kp_pos", "kd_pos", "kp_rot", "kd_rot"):
        _gains(cfg, f"controller.{key}", 3)
    for key in ("kp_swing", "kd_swing", "kp_joint", "kd_joint"):
        _gains(cfg, f"controller.{key}", None)
    fz_min = non_negative(cfg, "controller.fz_min", " [N]")
    fz_max = positive(cfg, "controller.fz_max", " [N]")
    if fz_max <= fz_min:
        raise ConfigError(f"controller.fz_max {fz_max:g}",
                          f"expected more than controller.fz_min ({fz_min:g} N)")
    positive(cfg, "controller.load_ramp", " [s]")
    early = number(cfg, "controller.early_touchdown")
    if not 0 < early < 1:
        raise ConfigError(f"controller.early_touchdown {early:g}",
                          "expected a fraction of the swing between 0 and 1")
    return sim
