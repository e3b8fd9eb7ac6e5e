"""Whole-body controller, the seed's equation 7: tau = tau_ff + PD(q_d, qdot_d).

tau_ff = h - S J_c^T f_d on the actuated joints: h the bias forces (gravity, Coriolis) of the
legs, f_d the contact forces chosen by the force QP (control/force_qp.py) to produce the desired
centroidal wrench: feed-forward from the plan's CoM acceleration plus PD on the CoM, and PD on
the trunk orientation. Swing legs get a Cartesian PD on the swing reference. q_d comes from one
differential-IK step of every foot's desired position in the desired trunk frame; the joint PD
is low-gain and absorbs the unexpected. Torques are clipped to the robot's limit and every
clipped joint-tick is counted; the torques before clipping are kept (``demanded``) for the
trial's torque-limit check.

A tick whose torque at a stance joint would exceed the limit solves the force QP again with every
stance joint's torque bounded to the limit less ``controller.torque_margin`` (the QP's forces
moved to the legs that can carry them, as HyQ's whole-body controllers bound joint torques);
where no such forces exist the first solution stands, clipped. A tick within the limits never
solves the second QP: its torques are the same bits as without it.

The joint limiter (``controller.joint_margin``, ``speed_limit``) adds, at every physics step of
the servo loop, a spring-damper torque on a joint nearer than the margin to its stop and a
damping torque on a joint faster than the speed limit, never taking a joint's torque past the
robot's limit: the joints are kept off their hard stops and under their speed limit, as the
scoring requires. A step with every joint inside both is the same bits as without it.
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np
from numpy.typing import NDArray

from locoplan.control.force_qp import (
    ForceQP,
    ForceQPBuilder,
    ForceQPProblem,
    QPSolveError,
    cone_rows,
)
from locoplan.control.params import ControllerParams
from locoplan.planning.cart_table import GRAVITY


@dataclass
class Reference:
    """What the controller tracks at one tick (world frame, SI units).

    com_*: (3,) CoM position [m], velocity [m/s], acceleration [m/s^2]; rot (3, 3): desired trunk
    orientation; omega, omega_dot (3,): desired angular velocity [rad/s], acceleration [rad/s^2];
    stance: legs in contact, with fz_max [N] (a ramp while loading or unloading) and normal (3,);
    feet_pos/feet_vel: desired foot-centre positions [m] and velocities [m/s].
    """

    com_pos: NDArray
    com_vel: NDArray
    com_acc: NDArray
    rot: NDArray
    omega: NDArray
    omega_dot: NDArray
    stance: dict[str, float]
    normals: dict[str, NDArray]
    feet_pos: dict[str, NDArray]
    feet_vel: dict[str, NDArray]


@dataclass
class ControlStats:
    ticks: int = 0
    torque_clipped: int = 0  # joint-ticks whose torque hit the limit
    qp_failures: int = 0
    torque_resolves: int = 0  # ticks the torque-bounded force QP was solved
    torque_infeasible: int = 0  # ...of which it had no solution (the first one stood)
    limiter_steps: int = 0  # servo steps (ticks without the servo loop) the joint limiter acted


def _as_slice(idx: NDArray) -> NDArray | slice:
    """idx as the equivalent slice when it is a run of consecutive indices, else idx."""
    if len(idx) and np.array_equal(idx, np.arange(idx[0], idx[0] + len(idx))):
        return slice(int(idx[0]), int(idx[0]) + len(idx))
    return idx


class WholeBodyController:
    """Computes joint torques from the MuJoCo state and a Reference. One per simulation."""

    def __init__(self, robot, m: mujoco.MjModel, params: ControllerParams,
                 friction: float | None = None) -> None:
        """params: the controller's parameters (controller.*, checked); friction: mu of the
        friction cones [-], or None for ``params.friction``. The trial passes the resolved
        value: ``controller.friction``, or the terrain's ``sim.friction`` when that is null
        (ControllerParams.cone_friction)."""
        self.robot = robot
        self.m = m
        self.legs = robot.legs
        self.idx = robot.leg_index
        self.mass = robot.mass
        self.inertia = robot.inertia
        self.kp_pos = np.asarray(params.kp_pos, float)
        self.kd_pos = np.asarray(params.kd_pos, float)
        self.kp_rot = np.asarray(params.kp_rot, float)
        self.kd_rot = np.asarray(params.kd_rot, float)
        self.kp_swing = params.kp_swing
        self.kd_swing = params.kd_swing
        self.kp_joint = params.kp_joint
        self.kd_joint = params.kd_joint
        # True: the joint PD runs at every physics step on the tick's joint references
        # (servo_torque); compute then leaves the tick's command in self.command, and its
        # torque, unclipped, is the tick's start only (record_demand sets demanded)
        self.servo = params.servo_loop
        mu = params.friction if friction is None else friction
        if mu is None:
            raise ValueError("controller.friction is null: pass the terrain's mu as friction=")
        self.mu = float(mu)
        self.fz_min = params.fz_min
        self.reg = params.force_reg
        self.wrench_weight = np.array([1.0, 1.0, 1.0, 10.0, 10.0, 10.0])
        self.tau_max = robot.torque_limit
        self.qp = ForceQP()
        # the torque-bounded re-solve: its own solvers (another constraint count per size)
        self.qp_torque = ForceQP()
        self.torque_margin = params.torque_margin
        self.qp_builder = ForceQPBuilder(self.mu, self.wrench_weight, self.reg)
        self.stats = ControlStats()
        self.demanded = np.zeros(m.nu)  # [N m] the last tick's torques before clipping
        self._jacc = np.zeros((3, m.nv))
        self._ik_damp = 1e-6 * np.eye(3)
        self._cone_key: tuple = ()
        self._sites = np.array([self.idx[leg].site for leg in self.legs])
        self._qvel = np.array([self.idx[leg].qvel for leg in self.legs])  # (4, 3)
        self._ctrl = np.array([self.idx[leg].ctrl for leg in self.legs])  # (4, 3)
        self._qpos = np.array([self.idx[leg].qpos for leg in self.legs])  # (4, 3)
        # per actuator: its joint's qpos and qvel index (the servo loop's encoders)
        act_qpos = np.zeros(m.nu, dtype=int)
        act_qvel = np.zeros(m.nu, dtype=int)
        act_qpos[self._ctrl] = self._qpos
        act_qvel[self._ctrl] = self._qvel
        # as slices where the indices run in order (HyQ's do): a view, not a gather, per step
        self._act_qpos: NDArray | slice = _as_slice(act_qpos)
        self._act_qvel: NDArray | slice = _as_slice(act_qvel)
        self.command = np.zeros((3, m.nu))  # servo loop: [tau_ff, q_ref, qd_ref] per actuator
        # The joint limiter: per actuator its joint's range less the margin as a midpoint and a
        # half-width (inf: no range, or no margin), so one comparison a step finds it idle
        jnt = m.actuator_trnid[:, 0]
        lo, hi = m.jnt_range[jnt, 0], m.jnt_range[jnt, 1]
        margin = params.joint_margin
        self.limiter = margin is not None or params.speed_limit is not None
        self._q_mid = 0.5 * (lo + hi)
        self._q_half = (np.where(m.jnt_limited[jnt] > 0, 0.5 * (hi - lo) - margin, np.inf)
                        if margin is not None else np.full(m.nu, np.inf))
        self._v_lim = np.inf if params.speed_limit is None else params.speed_limit
        self._k_lim, self._d_lim = params.joint_stiffness, params.joint_damping
        self._d_speed = params.speed_damping
        self._cone_G: NDArray | None = None
        self._gravity = np.array([0.0, 0.0, GRAVITY])  # [m/s^2] the support against it
        # every foot site's translational Jacobian (legs, 3, nv), and where in it the leg's
        # own joints' columns are (the flat indices of J (legs, 3, 3))
        n_legs = len(self.legs)
        self._jacs = np.zeros((n_legs, 3, m.nv))
        self._leg_cols = (np.arange(n_legs)[:, None, None] * 3 * m.nv
                          + np.arange(3)[None, :, None] * m.nv + self._qvel[:, None, :])

    # -- state read-out ------------------------------------------------------------------------
    def com_state(self, d: mujoco.MjData) -> tuple[NDArray, NDArray]:
        """Whole-body CoM position [m] and velocity [m/s] (d's position and velocity stages
        computed: mj_forward, or mj_step1 as the simulation leaves it)."""
        tb = self.robot.trunk_body
        mujoco.mj_jacSubtreeCom(self.m, d, self._jacc, tb)
        return d.subtree_com[tb].copy(), self._jacc @ d.qvel

    # -- control -------------------------------------------------------------------------------
    def desired_wrench(self, d: mujoco.MjData, ref: Reference, com: NDArray, vcom: NDArray):
        R = d.xmat[self.robot.trunk_body].reshape(3, 3)
        omega = R @ d.qvel[3:6]
        force = (
            self.mass * (ref.com_acc + self._gravity)
            + self.kp_pos * (ref.com_pos - com)
            + self.kd_pos * (ref.com_vel - vcom)
        )
        E = ref.rot @ R.T
        e_rot = 0.5 * np.array([E[2, 1] - E[1, 2], E[0, 2] - E[2, 0], E[1, 0] - E[0, 1]])
        I_w = R @ self.inertia @ R.T
        moment = (
            I_w @ ref.omega_dot + self.kp_rot * e_rot + self.kd_rot * (ref.omega - omega)
        )
        return np.concatenate([force, moment]), R

    def compute(self, d: mujoco.MjData, ref: Reference,
                com_state: tuple[NDArray, NDArray] | None = None) -> NDArray:
        """Joint torques (nu,) [N m] for the current state; d's position and velocity stages
        must be computed (mj_forward, or mj_step1 as the simulation leaves it).

        com_state: the CoM position and velocity of this state if the caller has them.
        """
        com, vcom = com_state if com_state is not None else self.com_state(d)
        b, R = self.desired_wrench(d, ref, com, vcom)
        legs = self.legs
        feet_now = d.site_xpos[self._sites]  # (4, 3)
        jacs = self._jacs
        for i, site in enumerate(self._sites):
            mujoco.mj_jacSite(self.m, d, jacs[i], None, site)
        J = jacs.take(self._leg_cols)  # (legs, 3, 3): each leg's own joint columns
        vfoot = jacs @ d.qvel  # (legs, 3) [m/s]
        stance = [i for i, leg in enumerate(legs) if leg in ref.stance]
        pos_d = np.array([ref.feet_pos[leg] for leg in legs])
        vel_d = np.array([ref.feet_vel[leg] for leg in legs])
        # The force each foot must exert on the ground's reaction: for the swing legs a
        # Cartesian PD force on the foot (the negative of a "ground force"), for the stance legs
        # (the rows overwritten below) the force QP's. All legs' PD at once: the same numbers.
        F = -(self.kp_swing * (pos_d - feet_now) + self.kd_swing * (vel_d - vfoot))
        solved = False  # the force QP solved this tick's stance forces
        if stance:
            names = [legs[i] for i in stance]
            fz_max = np.array([ref.stance[leg] for leg in names])
            fz_min = np.minimum(self.fz_min, 0.5 * fz_max)
            key = tuple((leg, id(ref.normals[leg])) for leg in names)
            if key != self._cone_key:  # the cone rows change only when the contacts do
                normals = np.array([ref.normals[leg] for leg in names])
                # Fortran order once: piqp takes G so, and gets all of it every tick
                self._cone_key = key
                self._cone_G = np.asfortranarray(cone_rows(normals, self.mu))
            assert self._cone_G is not None  # set above with the contacts
            prob = self.qp_builder.build(feet_now[stance], com, b, self._cone_G, fz_min, fz_max)
            try:
                f = self.qp.solve(prob).reshape(-1, 3)
                solved = True
            except QPSolveError:
                self.stats.qp_failures += 1
                f = np.tile([0.0, 0.0, self.mass * GRAVITY / len(stance)], (len(stance), 1))
            F[stance] = f
        # tau_ff = h - J^T f (seed eq. 7), per leg
        bias = d.qfrc_bias[self._qvel]  # (legs, 3) [N m] h of each leg's joints
        t_ff = bias - np.einsum("lij,li->lj", J, F)
        # Differential IK for all legs at once: desired foot in the desired trunk frame vs now.
        base_d = ref.com_pos - ref.rot @ self.robot.com_offset
        base = d.xpos[self.robot.trunk_body]
        Jb = np.einsum("ji,ljk->lik", R, J) + self._ik_damp  # R^T J per leg
        err = (pos_d - base_d) @ ref.rot - (feet_now - base) @ R
        vrel = (vel_d - ref.com_vel) @ ref.rot
        sol = np.linalg.solve(Jb, np.stack([err, vrel], axis=2))  # (4, 3, 2)
        dq = np.minimum(np.maximum(sol[:, :, 0], -0.3), 0.3)
        t_pd = self.kp_joint * dq + self.kd_joint * (sol[:, :, 1] - d.qvel[self._qvel])
        t_legs = t_ff + t_pd
        if (stance and solved and self.torque_margin is not None
                and (np.abs(t_legs[stance]) > self.tau_max).any()):
            f2 = self._torque_bounded(prob, J[stance], bias[stance], t_pd[stance])
            if f2 is not None:
                F[stance] = f2
                t_ff = bias - np.einsum("lij,li->lj", J, F)
                t_legs = t_ff + t_pd
        tau = np.zeros(self.m.nu)
        tau[self._ctrl] = t_legs
        self.stats.ticks += 1
        if self.limiter and not self.servo:  # the servo loop limits each step's torque
            tau = self.limit(d.qpos[self._act_qpos], d.qvel[self._act_qvel], tau)
        if self.servo:  # a new array each tick: an actuation delay line keeps the old ones
            self.command = np.zeros((3, self.m.nu))
            self.command[0, self._ctrl] = t_ff
            self.command[1, self._ctrl] = d.qpos[self._qpos] + dq
            self.command[2, self._ctrl] = sol[:, :, 1]
            return tau  # the servo loop makes, clips and counts the steps' torques
        self.demanded = tau
        self.stats.torque_clipped += int((np.abs(tau) > self.tau_max).sum())
        return np.minimum(np.maximum(tau, -self.tau_max), self.tau_max)

    def _torque_bounded(self, prob, J: NDArray, bias: NDArray, t_pd: NDArray) -> NDArray | None:
        """The force QP ``prob`` with each stance joint's torque h - J^T f + t_pd within the
        limit less the margin: forces (n, 3) [N], or None if piqp finds none. J (n, 3, 3): the
        stance feet's Jacobians in their legs' joints; bias (n, 3) [N m] the joints' bias
        forces h; t_pd (n, 3) [N m] the tick's joint PD (it does not depend on the forces)."""
        assert self.torque_margin is not None  # only called with a margin
        n = len(J)
        lim = self.tau_max - self.torque_margin
        rows = np.zeros((n, 3, n, 3))
        rows[np.arange(n), :, np.arange(n), :] = J.transpose(0, 2, 1)  # J_k^T per foot
        base = (bias + t_pd).ravel()
        self.stats.torque_resolves += 1
        try:
            G = np.asfortranarray(np.vstack([prob.G, rows.reshape(3 * n, 3 * n)]))
            f = self.qp_torque.solve(ForceQPProblem(
                P=prob.P, c=prob.c, G=G, h_l=np.concatenate([prob.h_l, base - lim]),
                h_u=np.concatenate([prob.h_u, base + lim])))
        except QPSolveError:
            self.stats.torque_infeasible += 1
            return None
        return f.reshape(-1, 3)

    def servo_torque(self, d: mujoco.MjData, command: NDArray) -> NDArray:
        """The servo loop's torque (nu,) [N m] at this physics step, unclipped: the command's
        feed-forward plus the joint PD from the joints' own encoders (d's qpos, qvel) to its
        references (controller.servo_loop; HyQ's joint boards run this loop at 1 kHz), and
        the joint limiter's torque (:meth:`limit`)."""
        q, qd = d.qpos[self._act_qpos], d.qvel[self._act_qvel]
        u = command[0] + self.kp_joint * (command[1] - q) + self.kd_joint * (command[2] - qd)
        return self.limit(q, qd, u) if self.limiter else u

    def limit(self, q: NDArray, qd: NDArray, u: NDArray) -> NDArray:
        """The torques u (nu,) [N m] with the joint limiter's added at joint positions q and
        speeds qd (nu,), per actuator's joint: a joint nearer than controller.joint_margin to a
        stop gets joint_stiffness per radian inside the margin plus joint_damping on its speed
        towards that stop; a joint faster than speed_limit gets speed_damping per rad/s beyond
        it. The added torque is bounded so that it takes no joint past the torque limit (a
        joint already past it can only be brought back). u itself where no joint is in either
        zone."""
        side = q - self._q_mid
        dist, speed = np.abs(side), np.abs(qd)
        if speed.max() <= self._v_lim and (dist <= self._q_half).all():
            return u  # every joint inside both zones (the servo loop's every step: kept short)
        self.stats.limiter_steps += 1
        inside = dist - self._q_half  # > 0: within the margin of a stop (or past it)
        fast = speed - self._v_lim  # > 0: faster than the speed limit
        out = np.sign(side)  # towards the nearer stop
        depth = np.maximum(inside, 0.0)
        b = -out * (self._k_lim * depth + self._d_lim * np.maximum(out * qd, 0.0) * (depth > 0))
        b = b - self._d_speed * np.sign(qd) * np.maximum(fast, 0.0)
        tm = self.tau_max
        return u + np.minimum(np.maximum(b, np.minimum(0.0, -tm - u)), np.maximum(0.0, tm - u))

    def record_demand(self, demanded: NDArray) -> None:
        """The servo loop's tick: ``demanded`` (nu,) [N m], per joint the step's torque of the
        largest magnitude, replaces compute's, for the torque-limit score and the stats."""
        self.demanded = demanded
        self.stats.torque_clipped += int((np.abs(demanded) > self.tau_max).sum())
