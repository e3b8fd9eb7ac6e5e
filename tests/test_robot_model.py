"""HyQ's MJCF against the URDF's numbers, and MuJoCo against Pinocchio on the same file."""

import mujoco
import numpy as np
import pinocchio as pin
import pytest
from omegaconf import OmegaConf

from locoplan.paths import configs_dir
from locoplan.robot.model import _mj_to_pin_q, load_robot


@pytest.fixture(scope="module")
def robot():
    return load_robot(OmegaConf.load(configs_dir() / "robot" / "hyq.yaml"))


def test_total_mass_is_the_urdfs(robot):
    # Sum of the URDF's <mass> tags: 59.1 + 4 x (2.93 + 2.638 + 0.881) = 84.896 kg.
    assert robot.mass == pytest.approx(84.896, abs=1e-6)


def test_nominal_feet_where_the_urdf_puts_them(robot):
    # Forward kinematics of hyq.urdf (Pinocchio's URDF parser, not our MJCF) at the nominal
    # posture HAA -0.2, front HFE 0.75 / KFE -1.5, hind HFE -0.75 / KFE 1.5 (paper.md section 9):
    # feet at (+-0.370773, +-0.324067, -0.577510) m in the trunk frame.
    expected = {
        "lf": (0.370773, 0.324067, -0.577510),
        "rf": (0.370773, -0.324067, -0.577510),
        "lh": (-0.370773, 0.324067, -0.577510),
        "rh": (-0.370773, -0.324067, -0.577510),
    }
    for leg, xyz in expected.items():
        np.testing.assert_allclose(robot.nominal_feet[leg], xyz, atol=1e-5)


def test_torque_limits_and_foot_radius(robot):
    m = robot.mj_model()
    assert m.nu == 12
    np.testing.assert_allclose(m.actuator_ctrlrange, np.tile([-150.0, 150.0], (12, 1)))
    for leg in robot.legs:
        gid = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, robot.leg_index[leg].foot)
        assert m.geom_size[gid][0] == pytest.approx(0.02175)


def test_mass_matrix_and_gravity_agree_with_pinocchio(robot):
    m = robot.mj_model()
    m.dof_damping[:] = 0.0
    d = mujoco.MjData(m)
    pm = pin.buildModelFromMJCF(str(robot.xml_path))
    pd = pm.createData()
    rng = np.random.default_rng(0)
    for _ in range(5):
        d.qpos[:] = m.qpos0
        d.qpos[0:3] = rng.normal(0, 0.3, 3)
        quat = rng.normal(size=4)
        d.qpos[3:7] = quat / np.linalg.norm(quat)
        lo, hi = m.jnt_range[1:, 0], m.jnt_range[1:, 1]
        d.qpos[7:] = rng.uniform(lo, hi)
        d.qvel[:] = 0.0
        mujoco.mj_forward(m, d)
        M_mj = np.zeros((m.nv, m.nv))
        mujoco.mj_fullM(m, d, M_mj)  # MuJoCo 4: (model, data, dst)
        q = _mj_to_pin_q(m, pm, d.qpos)
        M_pin = pin.crba(pm, pd, q)
        M_pin = np.triu(M_pin) + np.triu(M_pin, 1).T
        g_pin = pin.computeGeneralizedGravity(pm, pd, q)
        # MuJoCo's free joint takes its linear velocity in the world frame, Pinocchio's in the
        # base frame (both take the angular one in the base frame): v_mj = T v_pin with
        # T = diag(R, I). Joints map by name.
        perm = _dof_permutation(m, pm)
        T = np.eye(m.nv)
        T[0:3, 0:3] = d.xmat[1].reshape(3, 3)
        M_conv = T.T @ M_mj @ T
        g_conv = T.T @ d.qfrc_bias
        np.testing.assert_allclose(M_conv[np.ix_(perm, perm)], M_pin, atol=1e-8)
        np.testing.assert_allclose(g_conv[perm], g_pin, atol=1e-8)


def _dof_permutation(m, pm) -> np.ndarray:
    """MuJoCo dof index of each Pinocchio velocity index, by joint name."""
    perm = np.zeros(pm.nv, dtype=int)
    for jid in range(1, pm.njoints):
        j = pm.joints[jid]
        mj = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, pm.names[jid])
        perm[j.idx_v:j.idx_v + j.nv] = m.jnt_dofadr[mj] + np.arange(j.nv)
    return perm
