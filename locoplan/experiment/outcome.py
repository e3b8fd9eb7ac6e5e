"""How a trial ends: reached the goal, fell, stepped into a gap, a torque or joint limit, timed
out, diverged.

The paper's success (paper.md section 8): crossing without stepping into a gap and without
hitting torque or kinematic limits. So a limit ends the trial the moment it is exceeded (beyond
the ``scoring`` tolerances), and ``reached_goal`` is a success only because nothing ended the
trial before.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields
from typing import Any, ClassVar

import mujoco
import numpy as np

from locoplan.errors import ConfigError
from locoplan.experiment.status import Reason
from locoplan.sim.mujoco_sim import SimParams
from locoplan.terrain.scene import terrain_geoms

JOINTS = ("haa", "hfe", "kfe")


@dataclass(frozen=True)
class ScoringParams:
    """The limits that end a trial (config block ``scoring``; :class:`OutcomeMonitor`), built
    and checked at the edge (:meth:`from_config`). A tolerance or limit of inf (null in the
    config) is recorded in trial.json and never ends a trial; without a scoring block nothing
    but the fall, the gap, the goal and the timeout ends one."""

    torque_tolerance_s: float = math.inf  # [s]
    joint_range_tolerance: float = math.inf  # [rad]
    joint_speed_limit: float = math.inf  # [rad/s]
    joint_speed_tolerance: float = 0.0  # [rad/s] (null: 0)
    shank_contact_tolerance_s: float = math.inf  # [s]
    knee_radius: float = 0.0  # [m] (null: 0)
    foot_drop_tolerance: float = math.inf  # [m]

    UNITS: ClassVar[dict[str, str]] = {
        "torque_tolerance_s": "[s]", "joint_range_tolerance": "[rad]",
        "joint_speed_limit": "[rad/s]", "joint_speed_tolerance": "[rad/s]",
        "shank_contact_tolerance_s": "[s]", "knee_radius": "[m]", "foot_drop_tolerance": "[m]"}

    @classmethod
    def from_config(cls, cfg: Any) -> ScoringParams:
        """From the run's config (its ``scoring`` block, absent: :class:`ScoringParams()`); a
        one-line ConfigError naming the key for a value that is not a number >= 0 or null, or
        a key that is none of these."""
        from omegaconf import OmegaConf

        block = OmegaConf.select(cfg, "scoring", default=None)
        if block is None:
            return cls()
        names = [f.name for f in fields(cls)]
        unknown = sorted(set(block) - set(names))
        if unknown:
            raise ConfigError(f"scoring.{unknown[0]}", f"unknown key; known: {', '.join(names)}")
        values: dict[str, float] = {}
        for name in names:
            v = block.get(name)
            if v is None:  # the field's default: inf, or 0 for the two margins
                continue
            if isinstance(v, bool) or not isinstance(v, (int, float)) or math.isnan(v) or v < 0:
                raise ConfigError(f"scoring.{name} {v!r}", f"expected a number >= 0 "
                                  f"{cls.UNITS[name]} or null")
            values[name] = float(v)
        return cls(**values)


class OutcomeMonitor:
    """Checks the end conditions of a trial on the MuJoCo state (its position and velocity
    stages computed: all it reads), once per control tick, and keeps the per-trial limit and
    leg-contact numbers (:meth:`summary`).

    Checked in this order (the first that holds ends the trial):

    - torque_limit: a joint's demanded torque (the controller's output before clipping) beyond
      robot.torque_limit for longer than scoring.torque_tolerance_s without a break;
    - joint_limit: a joint more than scoring.joint_range_tolerance [rad] past its range (the
      MJCF's, i.e. the URDF's), or faster than scoring.joint_speed_limit plus
      scoring.joint_speed_tolerance [rad/s];
    - reached_goal: the CoM passed the terrain's goal x;
    - fell: trunk origin less than fall_height [m] above the ground under it, |roll| or |pitch|
      beyond fall_angle [rad], the trunk or a thigh touching the terrain, or one shank touching
      it for longer than scoring.shank_contact_tolerance_s without a break;
    - stepped_in_gap: a foot touches ground below the terrain's hole_below [m], or touches the
      terrain more than scoring.foot_drop_tolerance [m] below its reference height: the lower
      of the ground it lifted off from and its planned foothold (:meth:`set_foot_reference`;
      a foot sliding down a gap's wall, whatever hole_below says);
    - timeout: sim.max_time reached.

    Shank contacts shorter than the tolerance only count (``shank_contact_ticks``); a knee
    contact (a terrain contact of a thigh or shank within scoring.knee_radius of the knee joint)
    counts in ``knee_contact_ticks``; one on the thigh also ends the trial as fell (the knee
    sits inside the thigh capsule's end).
    """

    def __init__(self, m: mujoco.MjModel, robot, heightmap, sim: SimParams,
                 scoring: ScoringParams | None = None, control_dt: float | None = None) -> None:
        self.robot = robot
        self.hm = heightmap
        self.sim = sim
        self.terrain = terrain_geoms(m)  # the hfield, or the blocks (sim.terrain_geoms)
        # Geom ids of the scene (the terrain shifts the robot's): look the feet up by name.
        self.feet = {
            mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, robot.leg_index[leg].foot): leg
            for leg in robot.legs
        }
        body_geoms = []
        self.shanks: dict[int, int] = {}  # shank geom -> leg number
        self.thighs: dict[int, int] = {}
        for g in range(m.ngeom):
            name = mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_GEOM, g) or ""
            if name == "trunk" or name.endswith("_thigh"):
                body_geoms.append(g)
            for i, leg in enumerate(robot.legs):
                if name == f"{leg}_shank":
                    self.shanks[g] = i
                elif name == f"{leg}_thigh":
                    self.thighs[g] = i
        self.body_geoms = set(body_geoms)
        self.m = m
        self.detail = ""  # what ended the trial, in words (trial.json's "detail")

        # The 12 leg joints, legs in robot.legs order, HAA/HFE/KFE.
        jids = np.array([mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, f"{leg}_{j}_joint")
                         for leg in robot.legs for j in JOINTS])
        self.joint_names = [f"{leg}_{j}_joint" for leg in robot.legs for j in JOINTS]
        self._qadr = m.jnt_qposadr[jids]
        self._dadr = m.jnt_dofadr[jids]
        self._act = np.concatenate([robot.leg_index[leg].ctrl for leg in robot.legs])
        self._lo, self._hi = m.jnt_range[jids, 0].copy(), m.jnt_range[jids, 1].copy()
        self._limited = m.jnt_limited[jids].astype(bool)
        # the knee: origin of the KFE joint's body (the hinge axis passes through it)
        self._knee_body = m.jnt_bodyid[jids[2::3]]
        # Without scoring nothing but the fall, gap, goal and timeout ends a trial.
        self.scoring = scoring if scoring is not None else ScoringParams()
        self.tau_limit = float(robot.torque_limit)
        # [m] per foot geom: the lowest ground it should touch (set_foot_reference); none yet
        self._foot_ref: dict[int, float] = {}
        self._geom_of = {leg: g for g, leg in self.feet.items()}
        if scoring is not None and control_dt is None:
            raise ValueError("OutcomeMonitor: scoring needs the control period control_dt [s]")
        self.dt = float(control_dt or 0.0)  # [s] the control period: check() runs once per tick
        # running numbers of the trial
        self._over_ticks = np.zeros(len(jids), dtype=int)  # consecutive ticks beyond tau_limit
        self._shank_ticks = np.zeros(len(robot.legs), dtype=int)  # consecutive shank contact
        self.max_tau = 0.0
        self.max_overrun_ticks = 0
        self.max_range_excess = 0.0
        self.max_speed = 0.0
        self.shank_contact_ticks = 0
        self.knee_contact_ticks = 0
        self.first_shank_contact: str | None = None

    def set_foot_reference(self, leg: str, *heights: float) -> None:
        """The ground heights [m] ``leg``'s foot should not go deeper than (by more than
        scoring.foot_drop_tolerance) until the next call: its lift-off ground and its planned
        foothold at a swing's start (the lower counts), its contact point after standing."""
        self._foot_ref[self._geom_of[leg]] = float(min(heights))

    def _height(self, x: float, y: float) -> float:
        """HeightMap.height for one point, in plain floats (this runs every control tick)."""
        hm = self.hm
        ny, nx = hm.z.shape
        fx = min(max((x - hm.origin[0]) / hm.resolution, 0.0), nx - 1.0)
        fy = min(max((y - hm.origin[1]) / hm.resolution, 0.0), ny - 1.0)
        ix, iy = min(int(fx), nx - 2), min(int(fy), ny - 2)
        ax, ay = fx - ix, fy - iy
        z = hm.z
        return float((1 - ay) * ((1 - ax) * z[iy, ix] + ax * z[iy, ix + 1])
                     + ay * ((1 - ax) * z[iy + 1, ix] + ax * z[iy + 1, ix + 1]))

    def check_limits(self, d: mujoco.MjData, tau: np.ndarray | None) -> str | None:
        """torque_limit or joint_limit if one is exceeded now (beyond its tolerance), else None.

        tau: the torques (nu,) [N m] the controller demanded for the tick that led to d, before
        clipping; None skips the torque check. Call once per control tick: the torque overrun
        is timed in ticks of control_dt.
        """
        t = float(d.time)
        if tau is not None:
            demand = np.abs(tau[self._act])
            over = demand > self.tau_limit
            self._over_ticks = np.where(over, self._over_ticks + 1, 0)
            self.max_tau = max(self.max_tau, float(demand.max()))
            j = int(np.argmax(self._over_ticks))
            n = int(self._over_ticks[j])
            self.max_overrun_ticks = max(self.max_overrun_ticks, n)
            if n * self.dt > self.scoring.torque_tolerance_s + 1e-9:
                self.detail = (f"{self.joint_names[j]} demanded {tau[self._act][j]:.1f} N m, "
                               f"beyond the {self.tau_limit:g} N m limit for {n * self.dt:.3f} s "
                               f"at t={t:.2f} s")
                return Reason.TORQUE_LIMIT
        q = d.qpos[self._qadr]
        excess = np.where(self._limited, np.maximum(self._lo - q, q - self._hi), -np.inf)
        speed = np.abs(d.qvel[self._dadr])
        j = int(np.argmax(excess))
        self.max_range_excess = max(self.max_range_excess, float(excess[j]))
        if excess[j] > self.scoring.joint_range_tolerance:
            self.detail = (f"{self.joint_names[j]} at {q[j]:.3f} rad, {excess[j]:.3f} rad past "
                           f"its range [{self._lo[j]:.3f}, {self._hi[j]:.3f}] rad at t={t:.2f} s")
            return Reason.JOINT_LIMIT
        j = int(np.argmax(speed))
        self.max_speed = max(self.max_speed, float(speed[j]))
        limit, tol = self.scoring.joint_speed_limit, self.scoring.joint_speed_tolerance
        if speed[j] > limit + tol:
            self.detail = (f"{self.joint_names[j]} at {d.qvel[self._dadr][j]:.1f} rad/s, beyond "
                           f"the {limit:g} rad/s speed limit (+{tol:g} tolerated) at t={t:.2f} s")
            return Reason.JOINT_LIMIT
        return None

    def check(self, d: mujoco.MjData, com_x: float, tau: np.ndarray | None = None) -> str | None:
        """A reason from REASONS if the trial is over, else None (see the class docstring).

        tau: the controller's demanded torques of this tick, before clipping (check_limits).
        """
        reason = self.check_limits(d, tau)
        if reason is not None:
            return reason
        # contacts with the terrain: count shank and knee touches, find falls and gaps
        body_hit = gap_hit = None
        drop = 0.0
        shank_now = np.zeros(len(self._shank_ticks), dtype=bool)
        knee_now = False
        c = d.contact
        for i in range(d.ncon):
            g1, g2 = int(c.geom1[i]), int(c.geom2[i])
            other = g2 if g1 in self.terrain else g1 if g2 in self.terrain else -1
            if other < 0:
                continue
            leg = self.shanks.get(other, self.thighs.get(other))
            if leg is not None and not knee_now:
                knee = d.xpos[self._knee_body[leg]]
                knee_now = float(np.linalg.norm(c.pos[i] - knee)) < self.scoring.knee_radius
            if other in self.shanks:
                leg = self.shanks[other]
                if self.first_shank_contact is None:
                    x, y, z = c.pos[i]
                    self.first_shank_contact = (f"{self.robot.legs[leg]} shank at ({x:.2f}, "
                                                f"{y:.2f}, {z:.2f}) m, t={d.time:.2f} s")
                shank_now[leg] = True
            elif other in self.body_geoms:
                body_hit = body_hit if body_hit is not None else i
            elif other in self.feet and gap_hit is None:
                hole = self.hm.hole_below
                z = c.pos[i][2]
                if hole is not None and z < hole:
                    gap_hit = i
                elif (other in self._foot_ref
                      and z < self._foot_ref[other] - self.scoring.foot_drop_tolerance):
                    gap_hit = i
                    drop = self._foot_ref[other] - z
        self._shank_ticks = np.where(shank_now, self._shank_ticks + 1, 0)
        self.shank_contact_ticks += int(shank_now.any())
        self.knee_contact_ticks += int(knee_now)

        tb = self.robot.trunk_body
        if com_x >= self.hm.goal_x:
            self.detail = f"CoM passed the goal x={self.hm.goal_x:.2f} m"
            return Reason.REACHED_GOAL
        base = d.xpos[tb]
        ground = self._height(float(base[0]), float(base[1]))
        R = d.xmat[tb]  # row-major 3 x 3
        roll = math.atan2(R[7], R[8])
        pitch = -math.asin(min(max(R[6], -1.0), 1.0))
        if base[2] - ground < self.sim.fall_height:
            self.detail = f"trunk {base[2] - ground:.3f} m above the ground at x={base[0]:.2f} m"
            return Reason.FELL
        if max(abs(roll), abs(pitch)) > self.sim.fall_angle:
            self.detail = f"roll {roll:.2f} rad, pitch {pitch:.2f} rad at x={base[0]:.2f} m"
            return Reason.FELL
        if body_hit is not None:
            g = int(c.geom1[body_hit]) if int(c.geom2[body_hit]) in self.terrain \
                else int(c.geom2[body_hit])
            name = mujoco.mj_id2name(self.m, mujoco.mjtObj.mjOBJ_GEOM, g)
            self.detail = f"{name} touched the ground at x={c.pos[body_hit][0]:.2f} m"
            return Reason.FELL
        leg = int(np.argmax(self._shank_ticks))
        if self._shank_ticks[leg] * self.dt > self.scoring.shank_contact_tolerance_s + 1e-9:
            self.detail = (f"{self.robot.legs[leg]} shank on the ground for "
                           f"{self._shank_ticks[leg] * self.dt:.2f} s at t={d.time:.2f} s")
            return Reason.FELL
        if gap_hit is not None:
            g = int(c.geom1[gap_hit]) if int(c.geom2[gap_hit]) in self.terrain \
                else int(c.geom2[gap_hit])
            x, y, z = c.pos[gap_hit]
            self.detail = f"{self.feet[g]} foot in a gap at ({x:.2f}, {y:.2f}, {z:.2f}) m"
            if drop > 0:
                self.detail += (f", {drop:.2f} m below its lift-off ground or planned foothold "
                                f"(z {self._foot_ref[g]:.2f} m): slid down a wall")
            return Reason.STEPPED_IN_GAP
        if d.time >= self.sim.max_time:
            self.detail = f"{self.sim.max_time:.0f} s without reaching the goal"
            return Reason.TIMEOUT
        return None

    def summary(self) -> dict:
        """The trial's limit and leg-contact numbers (trial.json fields)."""
        return {
            "max_demanded_torque_nm": self.max_tau,
            "max_torque_overrun_s": self.max_overrun_ticks * self.dt,
            "max_joint_range_excess_rad": self.max_range_excess,
            "max_joint_speed_radps": self.max_speed,
            "shank_contact_ticks": self.shank_contact_ticks,
            "knee_contact_ticks": self.knee_contact_ticks,
            "first_shank_contact": self.first_shank_contact,
        }

    def foot_contacts(self, d: mujoco.MjData) -> dict[str, bool]:
        """Which feet touch the terrain now."""
        out = dict.fromkeys(self.robot.legs, False)
        c = d.contact
        for i in range(d.ncon):
            g1, g2 = int(c.geom1[i]), int(c.geom2[i])
            if g1 in self.terrain and g2 in self.feet:
                out[self.feet[g2]] = True
            elif g2 in self.terrain and g1 in self.feet:
                out[self.feet[g1]] = True
        return out
