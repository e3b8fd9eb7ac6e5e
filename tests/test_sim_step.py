"""Simulation.step and step_each (mj_step1 after the steps, mj_step2 first) leave MuJoCo's
data as plain mj_step calls followed by mj_forward do: the same state and the same
kinematics, contacts and bias forces the controller and the outcome monitor read."""

import mujoco
import numpy as np
import pytest

from locoplan.config import compose_config
from locoplan.experiment.trial import Scenario
from locoplan.sim.mujoco_sim import Simulation

N_SUB = 4


@pytest.fixture(scope="module")
def flat():
    cfg = compose_config(["terrain=flat", "planner=nominal"])
    return cfg, Scenario(cfg)


def _plain_copy(sim):
    d = mujoco.MjData(sim.m)
    mujoco.mj_copyData(d, sim.m, sim.d)
    return d


def _assert_same_read_out(d, ref):
    for name in ("time", "qpos", "qvel", "xpos", "xmat", "site_xpos", "subtree_com",
                 "qfrc_bias", "cvel", "act"):
        assert np.array_equal(getattr(d, name), getattr(ref, name)), name
    assert np.array_equal(d.warning.number, ref.warning.number)
    assert d.ncon == ref.ncon
    for name in ("geom1", "geom2", "pos", "dist"):
        assert np.array_equal(getattr(d.contact, name), getattr(ref.contact, name)), name


def _torques(rng, sim):
    return rng.normal(0.0, 20.0, sim.m.nu)


def _step_both(sim, ref, tau):
    """sim.step(tau) and the plain mj_step calls on ref, then compare what is read out."""
    sim.step(tau, N_SUB)
    if tau.ndim == 2:  # a motor lag's torques: one row per physics step
        for row in tau:
            ref.ctrl[:] = row
            mujoco.mj_step(sim.m, ref)
    else:
        ref.ctrl[:] = tau
        mujoco.mj_step(sim.m, ref, N_SUB)
    mujoco.mj_forward(sim.m, ref)
    _assert_same_read_out(sim.d, ref)


def test_step_is_mj_step_then_mj_forward(flat):
    _, sc = flat
    sim = Simulation(sc.robot, sc.heightmap, sc.sim, np.random.default_rng(0))
    ref = _plain_copy(sim)
    rng = np.random.default_rng(5)
    for k in range(30):
        if k % 3 == 2:  # a motor lag's torques: one row per physics step
            _step_both(sim, ref, np.array([_torques(rng, sim) for _ in range(N_SUB)]))
        else:
            _step_both(sim, ref, _torques(rng, sim))


def test_step_each_is_mj_step_then_mj_forward(flat):
    """The servo loop's path: the torque of each physics step is a function of its state."""
    _, sc = flat
    sim = Simulation(sc.robot, sc.heightmap, sc.sim, np.random.default_rng(1))
    ref = _plain_copy(sim)
    joints = sim.m.actuator_trnid[:, 0]
    qadr, dadr = sim.m.jnt_qposadr[joints], sim.m.jnt_dofadr[joints]
    q0 = sim.d.qpos[qadr].copy()

    def pd(d):
        return 300.0 * (q0 - d.qpos[qadr]) - 5.0 * d.qvel[dadr]

    for _ in range(30):
        sim.step_each(pd, N_SUB)
        for _ in range(N_SUB):
            ref.ctrl[:] = pd(ref)
            mujoco.mj_step(sim.m, ref)
        mujoco.mj_forward(sim.m, ref)
        _assert_same_read_out(sim.d, ref)


def test_a_state_changed_between_steps_is_stepped_from_scratch(flat):
    """A caller that moves the robot between steps (and forgets mj_forward) gets mj_step on
    the new state, not the staged passes of the old one."""
    _, sc = flat
    sim = Simulation(sc.robot, sc.heightmap, sc.sim, np.random.default_rng(2))
    rng = np.random.default_rng(6)
    for k in range(6):
        if k % 2:
            sim.d.qpos[2] += 0.01
            sim.d.qvel[0] += 0.05
        _step_both(sim, _plain_copy(sim), _torques(rng, sim))
