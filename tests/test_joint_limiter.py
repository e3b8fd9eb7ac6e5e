"""The whole-body controller's joint limiter (controller.joint_margin, joint_stiffness,
joint_damping, speed_limit, speed_damping): the servo loop pushes a joint back from within the
margin of its stop and damps one faster than the speed limit, never past the torque limit.

Checked by hand-computed torques, and in MuJoCo against closed forms: a joint pressed towards its
stop by a constant torque settles where the limiter's spring balances it (hi - margin + tau/K),
instead of on the hard stop; one driven by a constant torque settles at the speed where the
damping balances it."""

from __future__ import annotations

from dataclasses import replace

import mujoco
import numpy as np
import pytest

from locoplan.config import compose_config
from locoplan.control.wbc import WholeBodyController
from locoplan.experiment.trial import Scenario
from locoplan.sim.mujoco_sim import Simulation


@pytest.fixture(scope="module")
def scene():
    cfg = compose_config(["terrain=flat", "planner=nominal"])
    sc = Scenario(cfg)
    sim = Simulation(sc.robot, sc.heightmap, sc.sim, np.random.default_rng(0))
    sim.reset(np.random.default_rng(0), 0.0, 0.0)
    return sc, sim


def controller(sc, sim, **kw) -> WholeBodyController:
    return WholeBodyController(sc.robot, sim.m, replace(sc.controller, **kw), friction=0.7)


def actuator(sim, name: str) -> int:
    """The actuator index of joint ``name`` (its column in the torques)."""
    j = mujoco.mj_name2id(sim.m, mujoco.mjtObj.mjOBJ_JOINT, name)
    return int(np.flatnonzero(sim.m.actuator_trnid[:, 0] == j)[0])


def test_the_shipped_limiter_is_on_with_the_documented_values(scene):
    sc, _ = scene
    c = sc.controller
    assert (c.joint_margin, c.joint_stiffness, c.joint_damping) == (0.05, 3000.0, 20.0)
    assert c.joint_stiffness * c.joint_margin >= sc.robot.torque_limit  # saturates before the stop
    assert (c.speed_limit, c.speed_damping) == (10.0, 25.0)


def test_inside_both_zones_the_torques_are_the_same_object(scene):
    sc, sim = scene
    ctrl = controller(sc, sim)
    nu = sim.m.nu
    q = 0.5 * (sim.m.jnt_range[sim.m.actuator_trnid[:, 0]].sum(axis=1))  # mid-range
    u = np.linspace(-100.0, 100.0, nu)
    assert ctrl.limit(q, np.full(nu, 9.9), u) is u
    assert ctrl.stats.limiter_steps == 0


def test_a_joint_within_the_margin_is_pushed_back_by_the_spring_and_damper(scene):
    sc, sim = scene
    m = sim.m
    ctrl = controller(sc, sim, joint_margin=0.05, joint_stiffness=1000.0, joint_damping=30.0,
                      speed_limit=None)
    rng = m.jnt_range[m.actuator_trnid[:, 0]]
    q = rng.mean(axis=1)
    qd = np.zeros(m.nu)
    a, b = actuator(sim, "lf_hfe_joint"), actuator(sim, "rh_kfe_joint")
    q[a], qd[a] = rng[a, 1] - 0.02, 2.0  # 0.03 rad into the margin, moving on towards the stop
    q[b], qd[b] = rng[b, 0] - 0.01, 1.0  # past the lower stop, moving back in already
    u = np.zeros(m.nu)
    out = ctrl.limit(q, qd, u)
    assert out[a] == pytest.approx(-(1000.0 * 0.03 + 30.0 * 2.0))
    assert out[b] == pytest.approx(1000.0 * 0.06)  # no damping: it moves away from the stop
    others = np.ones(m.nu, bool)
    others[[a, b]] = False
    assert not out[others].any()
    assert ctrl.stats.limiter_steps == 1


def test_the_limiter_never_takes_a_joint_past_the_torque_limit(scene):
    sc, sim = scene
    m = sim.m
    ctrl = controller(sc, sim, joint_margin=0.05, joint_stiffness=1e5, joint_damping=0.0,
                      speed_limit=10.0, speed_damping=1e3)
    tm = ctrl.tau_max
    rng = m.jnt_range[m.actuator_trnid[:, 0]]
    q, qd, u = rng.mean(axis=1), np.zeros(m.nu), np.zeros(m.nu)
    q[0] = rng[0, 1]  # on the upper stop: 5000 N m of spring, pushing down
    u[0] = -100.0
    q[1] = rng[1, 0]  # on the lower stop, already past the torque limit the way it pushes
    u[1] = 200.0
    qd[2] = -14.0  # 4 rad/s too fast: 4000 N m of damping, pushing up
    u[2] = 120.0
    q[3] = rng[3, 1]  # on the upper stop, past the torque limit the same way
    u[3] = 180.0
    out = ctrl.limit(q, qd, u)
    assert out[0] == pytest.approx(-tm)
    assert out[1] == 200.0  # nothing added: it would take the joint further past the limit
    assert out[2] == pytest.approx(tm)
    assert out[3] == pytest.approx(-tm)  # brought back within the limit
    assert np.abs(out[:4]).max() <= max(tm, 200.0) + 1e-9


def _hold_others(d, q0, qa: int, va: int) -> None:
    """Every degree of freedom but the joint at qpos index qa (dof va) held at q0, at rest."""
    keep_q, keep_v = d.qpos[qa], d.qvel[va]
    d.qpos[:] = q0
    d.qvel[:] = 0.0
    d.qpos[qa], d.qvel[va] = keep_q, keep_v


def _drive(sc, sim, ctrl, joint: str, torque: float, q_start: float, steps: int):
    """Drive joint with a constant torque (plus the limiter's, if on) for steps of MuJoCo, in
    zero gravity, every other degree of freedom held (the trunk in the air): its (q, qd). Held:
    a huge armature on every other degree of freedom (their motion, and with it the coupling of
    the mass matrix through which the spinning leg's centrifugal forces act, vanishes), and
    their state reset each step: one joint of constant inertia."""
    m = sim.m
    d = mujoco.MjData(m)
    d.qpos[:] = sim.d.qpos
    d.qpos[2] += 1.0  # in the air
    j = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, joint)
    qa, va = m.jnt_qposadr[j], m.jnt_dofadr[j]
    d.qpos[qa] = q_start
    q0 = d.qpos.copy()
    a = actuator(sim, joint)
    gravity, armature = m.opt.gravity.copy(), m.dof_armature.copy()
    m.opt.gravity[:] = 0.0
    m.dof_armature[:] = 1e9
    m.dof_armature[va] = armature[va]
    try:
        for _ in range(steps):
            u = np.zeros(m.nu)
            u[a] = torque
            act = m.actuator_trnid[:, 0]
            q = d.qpos[m.jnt_qposadr[act]]
            qd = d.qvel[m.jnt_dofadr[act]]
            d.ctrl[:] = ctrl.limit(q, qd, u) if ctrl.limiter else u
            mujoco.mj_step(m, d)
            _hold_others(d, q0, qa, va)
    finally:
        m.opt.gravity[:] = gravity
        m.dof_armature[:] = armature
    return float(d.qpos[qa]), float(d.qvel[va])


def test_a_joint_pressed_towards_its_stop_settles_off_it_where_the_spring_balances(scene):
    sc, sim = scene
    m = sim.m
    name, torque, K, margin = "lf_hfe_joint", 40.0, 2000.0, 0.05
    j = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, name)
    hi = float(m.jnt_range[j, 1])
    on = controller(sc, sim, joint_margin=margin, joint_stiffness=K, joint_damping=20.0,
                    speed_limit=None)
    off = controller(sc, sim, joint_margin=None, speed_limit=None)
    q_on, qd_on = _drive(sc, sim, on, name, torque, hi - 0.3, 3000)
    q_off, _ = _drive(sc, sim, off, name, torque, hi - 0.3, 3000)
    # the closed form: tau = K (q - (hi - margin)); the MJCF's joint damping acts on speed only
    assert q_on == pytest.approx(hi - margin + torque / K, abs=5e-4)
    assert abs(qd_on) < 1e-3
    assert q_off > hi - 0.005  # without it: on the hard stop (its soft constraint's give)


def test_a_joint_driven_fast_settles_at_the_speed_where_the_damping_balances(scene):
    sc, sim = scene
    m = sim.m
    name, torque, v_lim, Ds = "lh_hfe_joint", 30.0, 10.0, 25.0
    j = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, name)
    lo, hi = m.jnt_range[j]
    viscous = float(m.dof_damping[m.jnt_dofadr[j]])  # the MJCF's joint damping [N m s/rad]
    ctrl = controller(sc, sim, joint_margin=None, speed_limit=v_lim, speed_damping=Ds)
    # 0.15 s from the lower stop: the speed settles within ~10 ms (I / Ds) once past 10 rad/s
    q, qd = _drive(sc, sim, ctrl, name, torque, lo + 0.05, 150)
    assert q < hi  # still moving inside its range
    # torque = Ds (v - v_lim) + viscous v
    assert qd == pytest.approx((torque + Ds * v_lim) / (Ds + viscous), rel=2e-3)
