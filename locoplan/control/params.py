"""The controller's numbers (config group ``controller``, configs/controller/wbc.yaml) as one
frozen, checked object: :class:`ControllerParams`, built once at the edge
(checks.check_run_config, which the scenario runs) and passed to what reads them (the
whole-body controller, the phase executor, the swing's shape and the coupled planner's model of
the executed swing and trunk), not the config (issue 11).

Every value is checked where it is built: a one-line ConfigError naming ``controller.<key>``
and what was expected (a negative gain, a gain list that is not three numbers, a NaN, a rate
whose period is not a whole number of physics steps, a key the group does not have, ...).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields
from typing import Any

from locoplan import checks
from locoplan.errors import ConfigError

Vec3 = tuple[float, float, float]

@dataclass(frozen=True)
class ControllerParams:
    """configs/controller/wbc.yaml's values (see each key's comment there), checked."""

    name: str  # the group's name (wbc)
    rate: float  # [Hz] control rate; its period is a whole number of sim.dt steps
    friction: float | None  # friction cones' mu > 0; None: the terrain's (sim.friction)
    fz_min: float  # [N] >= 0, a stance foot's minimum normal force
    fz_max: float  # [N] > fz_min
    force_reg: float  # >= 0, the force QP's regularization weight
    load_ramp: float  # [s] > 0
    kp_pos: Vec3  # [N/m] >= 0 each (x, y, z)
    kd_pos: Vec3  # [N s/m]
    kp_rot: Vec3  # [N m/rad]
    kd_rot: Vec3  # [N m s/rad]
    kp_swing: float  # [N/m] >= 0
    kd_swing: float  # [N s/m] >= 0
    kp_joint: float  # [N m/rad] >= 0
    kd_joint: float  # [N m s/rad] >= 0
    servo_loop: bool  # the joint PD at every physics step
    early_touchdown: float  # fraction of the swing in (0, 1)
    attitude_follow: float  # fraction in [0, 1] of the stance plane's roll/pitch
    late_reach_down: float  # [m] >= 0
    late_reach_time: float  # [s] >= 0
    normal_window: float  # [m] > 0
    normal_band: float  # [m] >= 0
    swing_hfe_margin: float | None  # [rad] >= 0; None: the swing HFE guard is off
    apex_window: tuple[float, float] | None  # apex times in (0, 1), start <= end; None: mid-swing
    swing_clearance: float  # [m] >= 0
    swing_apex_extra: float  # [m] >= 0
    swing_noise_sigmas: float  # >= 0 (absent: 0)
    stance_reach: float | None  # [m] > 0; None: the stance reach guard is off
    stance_rise_rate: float  # [m/s] > 0 (absent without a stance_reach: inf, unused)
    reflex_lift: float  # [m] >= 0
    torque_margin: float | None = None  # [N m] >= 0; None: no torque-bounded re-solve
    joint_margin: float | None = None  # [rad] >= 0; None: the servo loop's joint limiter is off
    joint_stiffness: float = 0.0  # [N m/rad] >= 0
    joint_damping: float = 0.0  # [N m s/rad] >= 0
    speed_limit: float | None = None  # [rad/s] > 0; None: no speed damping
    speed_damping: float = 0.0  # [N m s/rad] >= 0

    def cone_friction(self, terrain_mu: float) -> float:
        """The friction cones' mu: ``friction``, or the terrain's ``terrain_mu``
        (sim.friction) when that is None."""
        return float(terrain_mu if self.friction is None else self.friction)

    @classmethod
    def from_config(cls, cfg: Any, dt: float) -> ControllerParams:
        """From the run's config (its ``controller`` block) and the physics step ``dt`` [s]
        (sim.dt, checked: SimParams); a one-line ConfigError naming the key for a value no
        trial can run with or a key the block does not have. A key that may be null
        (friction, swing_hfe_margin, apex_window, stance_reach, torque_margin, joint_margin,
        speed_limit) is null when absent, and the limiter's gains then 0;
        swing_noise_sigmas absent is 0 and stance_rise_rate absent, with no stance_reach, inf
        (unused): configs written before these keys existed ran so; every other key must be
        given."""
        block = cfg.get("controller")
        if block is None:
            raise ConfigError("controller", "missing: expected the controller group")
        names = [f.name for f in fields(cls)]
        unknown = sorted(str(k) for k in set(block) - set(names))
        if unknown:
            raise ConfigError(f"controller.{unknown[0]}",
                              f"unknown key; known: {', '.join(names)}")
        c = _Keys(cfg)
        rate = c.positive("rate", " [Hz]")
        steps = 1.0 / (rate * dt)
        if steps < 1 - 1e-9 or abs(steps - round(steps)) > 1e-6 * steps:
            rates = ", ".join(f"{1.0 / (k * dt):g}" for k in (1, 2, 4, 5, 8, 10) if k * dt <= 1)
            raise ConfigError(f"controller.rate {rate:g}", "expected a rate whose period is a "
                              f"whole number of sim.dt = {dt:g} s steps (e.g. {rates} Hz)")
        friction = None if block.get("friction") is None else c.positive("friction")
        fz_min = c.non_negative("fz_min", " [N]")
        fz_max = c.positive("fz_max", " [N]")
        if fz_max <= fz_min:
            raise ConfigError(f"controller.fz_max {fz_max:g}",
                              f"expected more than controller.fz_min ({fz_min:g} N)")
        early = c.number("early_touchdown")
        if not 0 < early < 1:
            raise ConfigError(f"controller.early_touchdown {early:g}",
                              "expected a fraction of the swing between 0 and 1")
        follow = c.number("attitude_follow")
        if not 0 <= follow <= 1:
            raise ConfigError(f"controller.attitude_follow {follow:g}",
                              "expected a fraction between 0 and 1")
        name = block.get("name")
        if not isinstance(name, str):
            raise ConfigError(f"controller.name {name!r}", "expected a string (wbc)")
        servo = block.get("servo_loop")
        if not isinstance(servo, bool):
            raise ConfigError(f"controller.servo_loop {servo!r}", "expected true or false")
        margin = block.get("swing_hfe_margin")
        reach = block.get("stance_reach")
        torque_margin = block.get("torque_margin")
        joint_margin = block.get("joint_margin")
        speed_limit = block.get("speed_limit")
        # keys newer than the configs kept with older trials (locoplan show, the video rebuild
        # those): absent, what those trials ran with (no noise tolerance, no stance guard)
        sigmas = 0.0 if "swing_noise_sigmas" not in block else c.non_negative(
            "swing_noise_sigmas")
        rise = math.inf if reach is None and "stance_rise_rate" not in block else c.positive(
            "stance_rise_rate", " [m/s]")
        return cls(
            name=name, rate=rate, friction=friction, fz_min=fz_min, fz_max=fz_max,
            force_reg=c.non_negative("force_reg"), load_ramp=c.positive("load_ramp", " [s]"),
            kp_pos=_vec3(block, "kp_pos"), kd_pos=_vec3(block, "kd_pos"),
            kp_rot=_vec3(block, "kp_rot"), kd_rot=_vec3(block, "kd_rot"),
            kp_swing=c.non_negative("kp_swing"), kd_swing=c.non_negative("kd_swing"),
            kp_joint=c.non_negative("kp_joint"), kd_joint=c.non_negative("kd_joint"),
            servo_loop=servo, early_touchdown=early, attitude_follow=follow,
            late_reach_down=c.non_negative("late_reach_down", " [m]"),
            late_reach_time=c.non_negative("late_reach_time", " [s]"),
            normal_window=c.positive("normal_window", " [m]"),
            normal_band=c.non_negative("normal_band", " [m]"),
            swing_hfe_margin=None if margin is None else c.non_negative(
                "swing_hfe_margin", " [rad] or null"),
            apex_window=_apex_window(block),
            swing_clearance=c.non_negative("swing_clearance", " [m]"),
            swing_apex_extra=c.non_negative("swing_apex_extra", " [m]"),
            swing_noise_sigmas=sigmas,
            stance_reach=None if reach is None else c.positive("stance_reach", " [m] or null"),
            stance_rise_rate=rise,
            reflex_lift=c.non_negative("reflex_lift", " [m]"),
            torque_margin=None if torque_margin is None else c.non_negative(
                "torque_margin", " [N m] or null"),
            joint_margin=None if joint_margin is None else c.non_negative(
                "joint_margin", " [rad] or null"),
            joint_stiffness=0.0 if joint_margin is None else c.non_negative(
                "joint_stiffness", " [N m/rad]"),
            joint_damping=0.0 if joint_margin is None else c.non_negative(
                "joint_damping", " [N m s/rad]"),
            speed_limit=None if speed_limit is None else c.positive(
                "speed_limit", " [rad/s] or null"),
            speed_damping=0.0 if speed_limit is None else c.non_negative(
                "speed_damping", " [N m s/rad]"),
        )


class _Keys:
    """checks.number / positive / non_negative of ``controller.<key>`` (the errors name it)."""

    def __init__(self, cfg: Any) -> None:
        self.cfg = cfg

    def number(self, key: str) -> float:
        return checks.number(self.cfg, f"controller.{key}")

    def positive(self, key: str, unit: str = "") -> float:
        return checks.positive(self.cfg, f"controller.{key}", unit)

    def non_negative(self, key: str, unit: str = "") -> float:
        return checks.non_negative(self.cfg, f"controller.{key}", unit)


def _is_number(v: Any) -> bool:
    return not isinstance(v, bool) and isinstance(v, (int, float)) and math.isfinite(v)


def _vec3(block: Any, key: str) -> Vec3:
    """A gain per axis: a list of 3 numbers >= 0 (x, y, z)."""
    v = block.get(key)
    listed = _as_list(v)
    if listed is None or len(listed) != 3 or not all(_is_number(x) and x >= 0 for x in listed):
        raise ConfigError(f"controller.{key} {v if listed is None else listed!r}",
                          "expected a list of 3 numbers >= 0 (x, y, z)")
    return (float(listed[0]), float(listed[1]), float(listed[2]))


def _apex_window(block: Any) -> tuple[float, float] | None:
    """Two apex times in (0, 1) (control/swing.py divides by s and 1 - s), start <= end;
    null: mid-swing."""
    v = block.get("apex_window")
    if v is None:
        return None
    listed = _as_list(v)
    if listed is None or len(listed) != 2 or not all(_is_number(x) and 0 < x < 1
                                                     for x in listed) or listed[0] > listed[1]:
        raise ConfigError(f"controller.apex_window {v if listed is None else listed!r}",
                          "expected [start, end], two normalized times of the swing between 0 "
                          "and 1 (exclusive), start <= end, or null (mid-swing)")
    return (float(listed[0]), float(listed[1]))


def _as_list(v: Any) -> list | None:
    from omegaconf import ListConfig

    if isinstance(v, ListConfig):
        return list(v)
    if isinstance(v, (list, tuple)):
        return list(v)
    return None
