"""MuJoCo, headless: the scene (robot + terrain), the initial state, stepping, and the guards.

Physics errors are policy (as in dm_control): MuJoCo's warning counters are compared before and
after each step, and a new warning or a non-finite state raises SimulationDiverged.

After its steps the simulation computes only the position and velocity stages of the new state
(mj_step1, whose checks find nothing on a bounded state: kinematics, CoM, Jacobian inputs,
contacts, bias forces: all that the controller, the sensor and the outcome monitor read), and
the next step's first physics step completes it with mj_step2 (actuation, acceleration,
constraints, integration) once the torques are set: mj_step1 + mj_step2 is mj_step. A full
mj_forward there would solve the constraints for the old torques, which nothing reads and the
next mj_step solves again. """

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import mujoco
import numpy as np
from numpy.typing import NDArray

from locoplan.checks import non_negative, positive
from locoplan.errors import ConfigError
from locoplan.terrain.scene import DEFAULT_FRICTION, add_terrain


class SimulationDiverged(RuntimeError):
    """The simulation produced a warning or a non-finite state; carries the time and warning."""

    def __init__(self, t: float, what: str) -> None:
        super().__init__(f"simulation diverged at t={t:.3f} s: {what}")
        self.t = t
        self.what = what


WATCHED = np.array([int(w) for w in (
    mujoco.mjtWarning.mjWARN_INERTIA,
    mujoco.mjtWarning.mjWARN_CONTACTFULL,
    mujoco.mjtWarning.mjWARN_CNSTRFULL,
    mujoco.mjtWarning.mjWARN_BADQPOS,
    mujoco.mjtWarning.mjWARN_BADQVEL,
    mujoco.mjtWarning.mjWARN_BADQACC,
    mujoco.mjtWarning.mjWARN_BADCTRL,
)])


MAXVAL = float(mujoco.mjMAXVAL)
"""mj_checkPos and mj_checkVel reset a state with a value beyond it (or NaN)."""


@dataclass(frozen=True)
class SimParams:
    """The simulator's numbers (config block ``sim``), built and checked at the edge
    (:meth:`from_config`, called by checks.check_run_config, which the scenario runs)."""

    dt: float  # [s] MuJoCo time step
    max_time: float  # [s] simulated time after which a trial ends as timeout
    settle_time: float  # [s] standing before the first step
    init_pos_noise: float  # [m] std of the initial base x/y perturbation
    init_rot_noise: float  # [rad] std of the initial roll/pitch/yaw perturbation
    fall_height: float  # [m] trunk lower than this above the ground under it: fell
    fall_angle: float  # [rad] |roll| or |pitch| beyond it: fell
    friction: float  # the terrain's mu
    terrain_geoms: bool = False  # the terrain's blocks as box geoms (False: the hfield)

    @classmethod
    def from_config(cls, cfg: Any) -> SimParams:
        """From the run's config (its ``sim`` block); a one-line ConfigError naming the key for
        a value no simulation can run with. ``sim.terrain_geoms`` absent: false (configs written
        before it existed ran on the hfield)."""
        from omegaconf import OmegaConf

        dt = positive(cfg, "sim.dt", " [s]")
        max_time = positive(cfg, "sim.max_time", " [s]")
        settle = non_negative(cfg, "sim.settle_time", " [s]")
        if settle > max_time:
            raise ConfigError(f"sim.settle_time {settle:g}",
                              f"expected at most sim.max_time ({max_time:g} s)")
        pos_noise, rot_noise, fall_height = (non_negative(cfg, f"sim.{k}") for k in (
            "init_pos_noise", "init_rot_noise", "fall_height"))
        fall_angle = positive(cfg, "sim.fall_angle", " [rad]")
        friction = positive(cfg, "sim.friction")
        geoms = OmegaConf.select(cfg, "sim.terrain_geoms", default=False)
        if not isinstance(geoms, bool):
            raise ConfigError(f"sim.terrain_geoms {geoms!r}", "expected true or false")
        return cls(dt, max_time, settle, pos_noise, rot_noise, fall_height, fall_angle, friction,
                   geoms)


def build_model(robot, heightmap, dt: float, friction: float = DEFAULT_FRICTION,
                terrain_geoms: bool = False) -> mujoco.MjModel:
    """Compile the robot's MJCF with the heightmap as an hfield (or, ``terrain_geoms`` and the
    map has blocks, as box geoms: sim.terrain_geoms), at time step dt [s]; every contact with
    the terrain has sliding friction ``friction`` (sim.friction)."""
    spec = mujoco.MjSpec.from_file(str(robot.xml_path))
    spec.option.timestep = dt
    add_terrain(spec, heightmap, friction=friction, geoms=terrain_geoms)
    return spec.compile()


class Simulation:
    """One MuJoCo model and data; steps with torques held constant over a control period."""

    def __init__(self, robot, heightmap, params: SimParams, rng: np.random.Generator,
                 friction: float | None = None) -> None:
        """friction: the terrain's mu [-], or None for ``params.friction`` (sim.friction; a
        trial passes one drawn by errors.world.friction_range)."""
        self.robot = robot
        self.hm = heightmap
        mu = float(params.friction if friction is None else friction)
        self.m = build_model(robot, heightmap, params.dt, mu, params.terrain_geoms)
        self.d = mujoco.MjData(self.m)
        self._warn = np.zeros(len(WATCHED), dtype=int)
        # the state (qpos, qvel bytes) whose position and velocity stages d holds, or None
        self._staged: bytes | None = None
        self.reset(rng, params.init_pos_noise, params.init_rot_noise)

    def reset(self, rng: np.random.Generator, pos_noise: float, rot_noise: float) -> None:
        """Stand the robot on its nominal posture at the terrain's start, perturbed by the seed."""
        x0, y0 = self.hm.start
        dx, dy = rng.normal(0.0, pos_noise, 2)
        roll, pitch, yaw = rng.normal(0.0, rot_noise, 3)
        x, y = x0 + dx, y0 + dy
        quat = np.zeros(4)
        mujoco.mju_euler2Quat(quat, np.array([roll, pitch, yaw]), "xyz")
        mujoco.mj_resetData(self.m, self.d)
        self.d.qpos[:] = self.robot.nominal_qpos(self.m, np.array([x, y, 0.0]), quat)
        mujoco.mj_kinematics(self.m, self.d)
        # Lower the robot so that its lowest foot (given the perturbed attitude) rests on the
        # ground: a tilted trunk must not start with a foot inside the terrain.
        sites = [self.robot.leg_index[leg].site for leg in self.robot.legs]
        feet = self.d.site_xpos[sites]
        gap = feet[:, 2] - self.robot.foot_radius - self.hm.height(feet[:, 0], feet[:, 1])
        self.d.qpos[2] = -float(gap.min()) + 0.001
        mujoco.mj_forward(self.m, self.d)
        self._staged = self._state() if self._bounded() else None
        self._warn[:] = self.d.warning.number[WATCHED]

    @property
    def time(self) -> float:
        return float(self.d.time)

    def step_each(self, torque: Callable[[mujoco.MjData], NDArray], n: int) -> None:
        """n physics steps, each with the torques ``torque(d)`` (nu,) [N m] of the state at its
        start (a servo loop at the physics rate), then compute the new state's position and
        velocity stages (mj_step1: what is read between steps; see the module docstring)."""
        if n < 1:
            return self._after_step()
        self.d.ctrl[:] = torque(self.d)
        self._first_step()
        for _ in range(n - 1):
            self.d.ctrl[:] = torque(self.d)
            mujoco.mj_step(self.m, self.d)
        self._after_step()

    def step(self, ctrl: NDArray, n: int) -> None:
        """Apply ctrl (nu,) [N m] for n physics steps, or ctrl (n, nu): one row per step (a
        motor lag's torques), then compute the new state's position and velocity stages
        (mj_step1: what is read between steps; see the module docstring)."""
        if ctrl.ndim == 2:
            if len(ctrl) != n:
                raise ValueError(f"expected {n} rows of torques, got {len(ctrl)}")
            if n < 1:
                return self._after_step()
            self.d.ctrl[:] = ctrl[0]
            self._first_step()
            for row in ctrl[1:]:
                self.d.ctrl[:] = row
                mujoco.mj_step(self.m, self.d)
        elif n >= 1:
            self.d.ctrl[:] = ctrl
            self._first_step()
            if n > 1:
                mujoco.mj_step(self.m, self.d, n - 1)
        self._after_step()

    def _first_step(self) -> None:
        """One mj_step, ctrl and xfrc_applied set: mj_step2 alone where d holds the position and
        velocity stages of its state (left by reset or the last step, and qpos, qvel untouched
        since; a change of the model in between must be followed by mj_forward), else mj_step.
        A state mj_step's own checks would reset (|qpos| or |qvel| beyond mjMAXVAL) is never
        staged, so mj_step meets it as before."""
        staged, d = self._staged, self.d
        self._staged = None
        if staged is not None and staged == self._state():  # bit for bit
            mujoco.mj_step2(self.m, d)
        else:
            mujoco.mj_step(self.m, d)

    def _bounded(self) -> bool:
        """qpos and qvel within mjMAXVAL (False for NaN): mj_step's checks (mj_checkPos,
        mj_checkVel, in mj_step1) find nothing and reset nothing."""
        d = self.d
        return bool(np.abs(d.qpos).max() <= MAXVAL and np.abs(d.qvel).max() <= MAXVAL)

    def _state(self) -> bytes:
        """qpos and qvel, bit for bit (a cheap fingerprint of the state)."""
        return self.d.qpos.tobytes() + self.d.qvel.tobytes()

    def _after_step(self) -> None:
        d = self.d
        bounded = self._bounded()
        if bounded:  # mj_step1: the position and velocity passes of mj_step
            mujoco.mj_step1(self.m, d)
            self._staged = self._state()
        else:  # as before: the whole forward pass, then the checks below
            mujoco.mj_forward(self.m, d)
        now = d.warning.number[WATCHED]
        if (now > self._warn).any():
            w = mujoco.mjtWarning(int(WATCHED[int(np.argmax(now > self._warn))]))
            raise SimulationDiverged(self.time, f"MuJoCo warning {w.name}")
        # bounded implies finite
        if not bounded and not (np.isfinite(d.qpos).all() and np.isfinite(d.qvel).all()):
            raise SimulationDiverged(self.time, "non-finite state")
