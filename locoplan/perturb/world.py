"""State, actuation and world errors (issue 13): seeded models between the true world and what
the controller and planner read (configs/errors/*.yaml, blocks ``state``, ``actuation``,
``world``).

- :class:`StateSensor`: the base pose and velocity the controller and planner read are the truth
  plus white noise plus a drift (random walk, and a constant rate on the position). The sensor
  writes them into a second MjData (``d_est``) and recomputes the kinematics the controller uses
  (frames, Jacobians, CoM, bias forces); the physics and the outcome monitor keep the truth.
- :class:`Actuator`: the torque the joints get is the command of ``k`` control ticks ago plus
  white noise, clipped at the robot's limit, through a first-order motor lag (exact at the
  physics step).
- :class:`Pushes`: impulses on the trunk at seeded random times of the walk, as a constant force
  ``impulse / duration`` in ``d.xfrc_applied``.
- :func:`draw_friction`: the terrain's mu drawn per trial (the controller keeps its own mu).

Every model draws from its own generator ``default_rng([seed, 13, stream])``: the trial's other
draws (initial pose, terrain, CMA-ES) are untouched, and turning one model on changes no other's
numbers. Every model off (``errors=none``) costs nothing: the sensor hands back ``d`` itself and
the actuator the command.
"""

from __future__ import annotations

import math
from collections import deque
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import mujoco
import numpy as np
from numpy.typing import NDArray

from locoplan.errors import ConfigError

if TYPE_CHECKING:
    from locoplan.control.params import ControllerParams
    from locoplan.sim.mujoco_sim import SimParams

STREAMS = {"state": 1, "actuation": 2, "push": 3, "friction": 4}
"""The generator stream of each model: ``default_rng([seed, 13, STREAMS[name]])``."""


def error_rng(seed: int, model: str) -> np.random.Generator:
    """The seeded generator of one error model (13: the issue; see STREAMS)."""
    return np.random.default_rng([int(seed), 13, STREAMS[model]])


# -- parameters ------------------------------------------------------------------------------
def _number(block, where: str, key: str, default, unit: str, *, nullable: bool = False,
            positive: bool = False):
    value = block.get(key, default)
    if value is None and nullable:
        return None
    ok = isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value)
    if not ok or value < 0 or (positive and value == 0):
        bound = "> 0" if positive else ">= 0"
        null = " or null" if nullable else ""
        raise ConfigError(f"{where}.{key}", f"expected a finite number {bound} {unit}{null}, "
                          f"got {value!r}")
    return float(value)


def _vector(block, where: str, key: str, n: int, unit: str, default=None) -> NDArray | None:
    value = block.get(key, default)
    if value is None:
        return None
    try:
        vec = np.array([float(v) for v in value if not isinstance(v, bool)], float)
        size = len(value)
    except (TypeError, ValueError):
        vec, size = np.array([]), -1
    if vec.shape != (n,) or size != n or not np.isfinite(vec).all():
        raise ConfigError(f"{where}.{key}", f"expected a list of {n} finite numbers {unit}, "
                          f"got {value!r}")
    return vec


def _known(block, where: str, keys: set[str]) -> None:
    extra = sorted(set(block) - keys)
    if extra:
        raise ConfigError(f"{where}.{extra[0]}", f"unknown key; known: {', '.join(sorted(keys))}")


@dataclass(frozen=True)
class StateErrorParams:
    """White noise std per component (per control tick) and random-walk drift intensity of the
    base position [m], orientation [rad] (a world-frame rotation vector), linear velocity [m/s]
    (world frame) and angular velocity [rad/s] (trunk frame, as MuJoCo's free joint and a gyro);
    drift intensity in [unit/sqrt(s)]: the drift's std after t seconds is ``drift * sqrt(t)``.
    ``pos_drift_rate``: a constant world-frame drift of the position [m/s]."""

    noise: NDArray = field(default_factory=lambda: np.zeros(4))   # pos, rot, linvel, angvel
    drift: NDArray = field(default_factory=lambda: np.zeros(4))
    pos_drift_rate: NDArray = field(default_factory=lambda: np.zeros(3))

    QUANTITIES = ("pos", "rot", "linvel", "angvel")
    UNITS = ("[m]", "[rad]", "[m/s]", "[rad/s]")

    @property
    def active(self) -> bool:
        return bool(self.noise.any() or self.drift.any() or self.pos_drift_rate.any())

    @classmethod
    def from_block(cls, block, where: str = "errors.state") -> StateErrorParams:
        q, units = cls.QUANTITIES, cls.UNITS
        keys = {f"{n}_noise" for n in q} | {f"{n}_drift" for n in q} | {"pos_drift_rate"}
        _known(block, where, keys)
        noise = [_number(block, where, f"{n}_noise", 0.0, u) for n, u in zip(q, units, strict=True)]
        drift = [_number(block, where, f"{n}_drift", 0.0, u[:-1] + "/sqrt(s)]")
                 for n, u in zip(q, units, strict=True)]
        rate = _vector(block, where, "pos_drift_rate", 3, "[m/s]", [0.0, 0.0, 0.0])
        assert rate is not None  # it has a default
        return cls(np.array(noise), np.array(drift), rate)


@dataclass(frozen=True)
class ActuationParams:
    """torque_noise [N m] std per joint and control tick; delay [s] (whole control ticks);
    bandwidth [Hz] the motor's first-order cutoff, None: an ideal motor."""

    torque_noise: float = 0.0
    delay: float = 0.0
    bandwidth: float | None = None

    @property
    def active(self) -> bool:
        return self.torque_noise > 0 or self.delay > 0 or self.bandwidth is not None

    @classmethod
    def from_block(cls, block, where: str = "errors.actuation") -> ActuationParams:
        _known(block, where, {"torque_noise", "delay", "bandwidth"})
        return cls(
            _number(block, where, "torque_noise", 0.0, "[N m]"),
            _number(block, where, "delay", 0.0, "[s]"),
            _number(block, where, "bandwidth", None, "[Hz]", nullable=True, positive=True),
        )

    def delay_ticks(self, control_dt: float) -> int:
        """The delay in control ticks; a ConfigError unless it is a whole number of them."""
        k = round(self.delay / control_dt)
        if abs(k * control_dt - self.delay) > 1e-6 * control_dt + 1e-12:
            raise ConfigError("errors.actuation.delay", f"expected a whole number of control "
                              f"periods ({control_dt:g} s at controller.rate), got {self.delay!r}")
        return k


@dataclass(frozen=True)
class WorldParams:
    """Pushes: magnitude uniform in [push_impulse_min, push_impulse] [N s], horizontal direction
    uniform in [push_yaw_min, push_yaw_max] [rad] (world frame, 0 = +x), a force held for
    push_duration [s], one push at a uniform time in every push_interval [s] of walking.
    friction_range: (lo, hi) the terrain's mu drawn uniform per trial, None: sim.friction."""

    push_impulse: float = 0.0
    push_impulse_min: float | None = None
    push_yaw_min: float = -math.pi
    push_yaw_max: float = math.pi
    push_duration: float = 0.1
    push_interval: float = 5.0
    friction_range: tuple[float, float] | None = None

    @property
    def pushes(self) -> bool:
        return self.push_impulse > 0

    @classmethod
    def from_block(cls, block, where: str = "errors.world") -> WorldParams:
        keys = {"push_impulse", "push_impulse_min", "push_yaw_min", "push_yaw_max",
                "push_duration", "push_interval", "friction_range"}
        _known(block, where, keys)
        imp = _number(block, where, "push_impulse", 0.0, "[N s]")
        imp_min = _number(block, where, "push_impulse_min", None, "[N s]", nullable=True)
        if imp_min is not None and imp_min > imp:
            raise ConfigError(f"{where}.push_impulse_min", f"expected at most push_impulse "
                              f"({imp:g} N s), got {imp_min!r}")
        yaw = []
        for key, default in (("push_yaw_min", -math.pi), ("push_yaw_max", math.pi)):
            v = block.get(key, default)
            if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
                raise ConfigError(f"{where}.{key}", f"expected a finite angle [rad], got {v!r}")
            yaw.append(float(v))
        if yaw[0] > yaw[1]:
            raise ConfigError(f"{where}.push_yaw_min", f"expected at most push_yaw_max "
                              f"({yaw[1]:g} rad), got {yaw[0]!r}")
        dur = _number(block, where, "push_duration", 0.1, "[s]", positive=True)
        interval = _number(block, where, "push_interval", 5.0, "[s]", positive=True)
        if interval < dur:
            raise ConfigError(f"{where}.push_interval", f"expected at least push_duration "
                              f"({dur:g} s), got {interval!r}")
        fr = _vector(block, where, "friction_range", 2, "[-] (lo, hi)")
        if fr is not None and not 0 < fr[0] <= fr[1]:
            raise ConfigError(f"{where}.friction_range", f"expected 0 < lo <= hi, got "
                              f"{[float(v) for v in fr]}")
        return cls(imp, imp_min, yaw[0], yaw[1], dur, interval,
                   None if fr is None else (float(fr[0]), float(fr[1])))


@dataclass(frozen=True)
class ErrorParams:
    """The three blocks of ``cfg.errors`` this module reads, checked."""

    state: StateErrorParams
    actuation: ActuationParams
    world: WorldParams

    @classmethod
    def from_config(cls, cfg, control_dt: float) -> ErrorParams:
        """Read and check ``cfg.errors.{state,actuation,world}`` (a missing block or key: off);
        the delay must be whole control ticks of ``control_dt`` [s] (:func:`control_period`)."""
        errors = cfg.get("errors") or {}
        out = cls(StateErrorParams.from_block(errors.get("state") or {}),
                  ActuationParams.from_block(errors.get("actuation") or {}),
                  WorldParams.from_block(errors.get("world") or {}))
        out.actuation.delay_ticks(control_dt)
        return out


def control_steps(sim: SimParams, controller: ControllerParams) -> int:
    """Physics steps per control tick (the trial loop's), from the checked parameters
    (ControllerParams.from_config makes sure the control period is a whole number of them)."""
    return max(1, round(1.0 / (controller.rate * sim.dt)))


def control_period(sim: SimParams, controller: ControllerParams) -> float:
    """[s] one control tick: a whole number of physics steps (as the trial loop runs it)."""
    return control_steps(sim, controller) * sim.dt


# -- state -----------------------------------------------------------------------------------
class StateSensor:
    """The base state the controller and planner read: truth + white noise + drift.

    ``observe(d)`` once per control tick (after the physics step) returns the MjData the
    controller should read: ``d`` itself when the model is off, else ``d_est``: a copy of the
    true joint state with the perturbed base, its kinematics recomputed (mj_kinematics,
    mj_comPos, mj_comVel and the bias forces of mj_rne: everything the controller reads;
    collisions and the constraint solver are not run).
    """

    def __init__(self, m: mujoco.MjModel, params: StateErrorParams,
                 rng: np.random.Generator) -> None:
        self.m = m
        self.p = params
        self.rng = rng
        self.active = params.active
        self.d_est = mujoco.MjData(m) if self.active else None
        if self.d_est is not None:  # views made once (each attribute read makes a new one)
            self._qpos_est, self._qvel_est = self.d_est.qpos, self.d_est.qvel
        self._bias = np.zeros((4, 3))     # random-walk drift per quantity
        self._t_prev: float | None = None
        self._sq = np.zeros(4)            # sum of squared error norms (for the RMS)
        self._n = 0
        self._dq = np.zeros(4)
        self._q = np.zeros(4)

    def observe(self, d: mujoco.MjData) -> mujoco.MjData:
        if not self.active:
            return d
        t = float(d.time)
        if self._t_prev is not None:
            step = math.sqrt(max(0.0, t - self._t_prev))
            self._bias += self.p.drift[:, None] * step * self.rng.standard_normal((4, 3))
        self._t_prev = t
        err = self._bias + self.p.noise[:, None] * self.rng.standard_normal((4, 3))
        err[0] += self.p.pos_drift_rate * t
        self._sq += (err * err).sum(axis=1)
        self._n += 1

        de = self.d_est
        assert de is not None  # made when active
        de.time = t
        qpos, qpos_est, qvel_est = d.qpos, self._qpos_est, self._qvel_est
        qpos_est[:] = qpos
        qvel_est[:] = d.qvel
        qpos_est[0:3] += err[0]
        angle = math.sqrt(err[1] @ err[1])
        if angle > 0:
            mujoco.mju_axisAngle2Quat(self._dq, err[1] / angle, angle)
            mujoco.mju_mulQuat(self._q, self._dq, qpos[3:7])  # world-frame error: dq * q
            qpos_est[3:7] = self._q
        qvel_est[0:3] += err[2]
        qvel_est[3:6] += err[3]
        m = self.m
        mujoco.mj_kinematics(m, de)
        mujoco.mj_comPos(m, de)
        mujoco.mj_comVel(m, de)
        mujoco.mj_rne(m, de, 0, de.qfrc_bias)
        return de

    def summary(self) -> dict:
        """RMS over the observations of each error's norm: pos [m], rot [rad], linvel [m/s],
        angvel [rad/s] (zeros when off)."""
        rms = np.sqrt(self._sq / self._n) if self._n else np.zeros(4)
        return {f"{q}_rms": float(v) for q, v in zip(StateErrorParams.QUANTITIES, rms, strict=True)}


# -- actuation -------------------------------------------------------------------------------
class Actuator:
    """Commanded torques -> the torques the joints get, per control tick.

    ``apply(tau)``: the command of ``delay_ticks`` ticks ago (a FIFO; the first command fills
    it: the robot starts with its motors at steady state), plus white noise N(0, torque_noise)
    per joint, clipped at +-tau_max; through the motor lag ``y' = 2 pi f_c (u - y)`` discretised
    exactly at the physics step (``y += (1 - exp(-2 pi f_c dt)) (u - y)`` per step, the value
    after the update held over that step). Returns (nu,) torques, or (n_sub, nu): one row per
    physics step, when the motor lag is on.
    """

    def __init__(self, params: ActuationParams, nu: int, n_sub: int, dt: float,
                 tau_max: float, rng: np.random.Generator) -> None:
        self.p = params
        self.active = params.active
        self.k = params.delay_ticks(n_sub * dt)
        self.n_sub = n_sub
        self.tau_max = float(tau_max)
        self.rng = rng
        self.alpha = (1.0 - math.exp(-2.0 * math.pi * params.bandwidth * dt)
                      if params.bandwidth is not None else None)
        self._fifo: deque[NDArray] = deque(maxlen=self.k + 1)
        self._y: NDArray | None = None
        self._noise_sq = 0.0
        self._noise_n = 0
        self.nu = nu

    def apply(self, tau: NDArray) -> NDArray:
        if not self.active:
            return tau
        u = np.array(self.delayed(np.array(tau, float)), float) + self.tick_noise()
        if self.alpha is None:
            return self.step_torque(u)
        return np.array([self.step_torque(u) for _ in range(self.n_sub)])

    # -- the parts of apply; the servo loop (controller.servo_loop) calls them itself: the
    # command delayed per tick, the torque made at every physics step from it and the joints
    def delayed(self, cmd: NDArray) -> NDArray:
        """The command (any array) of ``delay_ticks`` ticks ago (a FIFO; the first command
        fills it)."""
        if self.k == 0:
            return cmd
        if not self._fifo:
            self._fifo.extend([cmd] * (self.k + 1))
        else:
            self._fifo.append(cmd)
        return self._fifo[0]

    def tick_noise(self) -> NDArray | float:
        """This tick's torque noise (nu,) [N m], held over its physics steps (0.0 when off)."""
        if self.p.torque_noise <= 0:
            return 0.0
        noise = self.p.torque_noise * self.rng.standard_normal(self.nu)
        self._noise_sq += float(noise @ noise)
        self._noise_n += self.nu
        return noise

    def step_torque(self, u: NDArray) -> NDArray:
        """One physics step's torque from the motor's input u (noise included): clipped at
        +-tau_max, then one step of the motor lag when it is on."""
        u = np.minimum(np.maximum(u, -self.tau_max), self.tau_max)
        if self.alpha is None:
            return u
        if self._y is None:
            self._y = u.copy()
        self._y += self.alpha * (u - self._y)
        return self._y.copy()

    def summary(self) -> dict:
        return {
            "delay_ticks": self.k,
            "torque_noise_rms": (math.sqrt(self._noise_sq / self._noise_n)
                                 if self._noise_n else 0.0),
            "motor_bandwidth_hz": self.p.bandwidth,
        }


# -- world -----------------------------------------------------------------------------------
@dataclass(frozen=True)
class Push:
    t: float              # [s] start (a control tick)
    impulse: NDArray      # (3,) [N s] world frame, horizontal
    duration: float       # [s] held this long: a whole number of control periods


class Pushes:
    """Seeded pushes on the trunk: one in each ``push_interval`` of the walk (after the
    settle, up to max_time), at a uniform time within it rounded to a control tick; force
    ``impulse / duration`` held for ``push_duration`` rounded to whole ticks (so the impulse
    delivered is exactly the drawn one). ``apply(d, t)`` before each control tick's physics
    steps sets ``d.xfrc_applied`` of the trunk (at its centre of mass)."""

    def __init__(self, params: WorldParams, trunk_body: int, settle: float, max_time: float,
                 control_dt: float, rng: np.random.Generator) -> None:
        self.body = trunk_body
        self.schedule: list[Push] = []
        self.active = params.pushes
        if not self.active:
            return
        lo = params.push_impulse if params.push_impulse_min is None else params.push_impulse_min
        ticks = max(1, round(params.push_duration / control_dt))
        n = math.ceil((max_time - settle) / params.push_interval - 1e-9)
        for i in range(max(0, n)):
            t = settle + (i + rng.uniform()) * params.push_interval
            mag = rng.uniform(lo, params.push_impulse)
            yaw = rng.uniform(params.push_yaw_min, params.push_yaw_max)
            t = round(t / control_dt) * control_dt
            imp = mag * np.array([math.cos(yaw), math.sin(yaw), 0.0])
            self.schedule.append(Push(t, imp, ticks * control_dt))
        self._on = False

    def force(self, t: float) -> NDArray:
        """(3,) [N] the pushing force over the control tick starting at t."""
        f = np.zeros(3)
        for p in self.schedule:
            if p.t - 1e-9 <= t < p.t + p.duration - 1e-9:
                f += p.impulse / p.duration
        return f

    def apply(self, d: mujoco.MjData, t: float) -> None:
        if not self.active:
            return
        f = self.force(t)
        if f.any() or self._on:
            d.xfrc_applied[self.body, 0:3] = f
            self._on = bool(f.any())

    def delivered(self, t_end: float) -> list[dict]:
        """The pushes that started before t_end [s]: time [s], impulse (3,) [N s] (the part
        delivered when the trial ended during one), duration [s]."""
        out = []
        for p in self.schedule:
            if p.t < t_end - 1e-9:
                frac = min(1.0, (t_end - p.t) / p.duration)
                out.append({"t": p.t, "impulse": (frac * p.impulse).tolist(),
                            "duration": p.duration})
        return out


def draw_friction(params: WorldParams, rng: np.random.Generator) -> float | None:
    """The terrain's mu for this trial, uniform in friction_range; None when that is off."""
    if params.friction_range is None:
        return None
    lo, hi = params.friction_range
    return float(rng.uniform(lo, hi))
