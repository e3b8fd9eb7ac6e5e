"""The whole-body controller's torque-bounded re-solve (controller.torque_margin): a tick whose
torque at a stance joint would pass the limit solves the force QP again with every stance joint
within the limit less the margin. Checked against the torques the forces really cost (h - J^T f
plus the tick's PD, recomputed here from MuJoCo's Jacobians), against an independent solve of the
same bounded QP (scipy's SLSQP), and, within the limits, bitwise against the controller without
the re-solve."""

from __future__ import annotations

from dataclasses import replace

import mujoco
import numpy as np
import pytest
from scipy.optimize import minimize

from locoplan.config import compose_config
from locoplan.control.attitude import rotation
from locoplan.control.force_qp import cone_rows
from locoplan.control.wbc import Reference, WholeBodyController
from locoplan.experiment.trial import Scenario
from locoplan.sim.mujoco_sim import Simulation


@pytest.fixture(scope="module")
def standing():
    """HyQ standing on flat ground, its state computed (mj_forward), and its scenario."""
    cfg = compose_config(["terrain=flat", "planner=nominal"])
    sc = Scenario(cfg)
    sim = Simulation(sc.robot, sc.heightmap, sc.sim, np.random.default_rng(0))
    sim.reset(np.random.default_rng(0), 0.0, 0.0)
    sim.d.qpos[2] -= 0.002  # every foot on the ground
    mujoco.mj_forward(sim.m, sim.d)
    return sc, sim


def controller(sc, sim, margin):
    params = replace(sc.controller, torque_margin=margin)
    return WholeBodyController(sc.robot, sim.m, params, friction=0.7)


def reference(ctrl, d, pitch: float) -> Reference:
    """Stand where the robot is, all four feet on the ground, the trunk asked to pitch nose up
    by ``pitch`` [rad] (the orientation PD's moment loads the legs unevenly)."""
    com, _ = ctrl.com_state(d)
    legs = ctrl.legs
    feet = {leg: d.site_xpos[ctrl.idx[leg].site].copy() for leg in legs}
    up = np.array([0.0, 0.0, 1.0])
    return Reference(com_pos=com, com_vel=np.zeros(3), com_acc=np.zeros(3),
                     rot=rotation(0.0, -pitch, 0.0), omega=np.zeros(3), omega_dot=np.zeros(3),
                     stance=dict.fromkeys(legs, 800.0), normals=dict.fromkeys(legs, up),
                     feet_pos=feet, feet_vel={leg: np.zeros(3) for leg in legs})


def leg_torques(ctrl, tau):
    return np.array([tau[ctrl.idx[leg].ctrl] for leg in ctrl.legs])  # (4, 3) [N m]


def test_within_the_limits_the_torques_are_the_same_bits(standing):
    sc, sim = standing
    on, off = controller(sc, sim, 5.0), controller(sc, sim, None)
    ref = reference(on, sim.d, 0.0)
    tau_on, tau_off = on.compute(sim.d, ref), off.compute(sim.d, ref)
    assert np.abs(tau_on).max() < sc.robot.torque_limit  # standing: far below 150 N m
    np.testing.assert_array_equal(tau_on, tau_off)
    assert on.stats.torque_resolves == 0


def test_a_stance_joint_over_the_limit_is_brought_within_it(standing):
    sc, sim = standing
    m, d = sim.m, sim.d
    pitch = 0.15
    off = controller(sc, sim, None)
    tau_free = leg_torques(off, off.compute(d, reference(off, d, pitch)))
    # a limit the free solution passes at its most loaded joint, and a margin
    limit, margin = float(np.abs(tau_free).max()) - 4.0, 3.0
    on = controller(sc, sim, margin)
    on.tau_max = limit
    ref = reference(on, d, pitch)
    tau = leg_torques(on, on.compute(d, ref))
    assert np.abs(tau_free).max() > limit  # without the re-solve: past the limit
    assert on.stats.torque_resolves == 1 and on.stats.torque_infeasible == 0
    assert np.abs(tau).max() <= limit - margin + 1e-3
    # the forces the re-solve chose, recovered from the torques it sent: h - J^T f + PD, the PD
    # being the free controller's (it does not depend on the forces)
    J = np.zeros((4, 3, m.nv))
    for i, leg in enumerate(on.legs):
        mujoco.mj_jacSite(m, d, J[i], None, on.idx[leg].site)
    Jl = np.array([J[i][:, on.idx[leg].qvel] for i, leg in enumerate(on.legs)])  # (4, 3, 3)
    bias = np.array([d.qfrc_bias[on.idx[leg].qvel] for leg in on.legs])
    JlT = Jl.transpose(0, 2, 1)
    f_free = np.linalg.solve(JlT, (bias - tau_free + _pd(off, d, ref))[..., None])[..., 0]
    f = np.linalg.solve(JlT, (bias - tau + _pd(off, d, ref))[..., None])[..., 0]
    # inside the friction cones and the normal-force bounds
    G = cone_rows(np.tile([0.0, 0.0, 1.0], (4, 1)), on.mu).reshape(4, 5, 12)
    rows = np.einsum("kri,i->kr", G, f.ravel())
    assert (rows[:, :4] <= 1e-3).all() and (rows[:, 4] >= on.fz_min - 1e-3).all()
    # the wrench the re-solve gives up is the least an independent solver of the same bounded
    # QP gives up (SLSQP from the free solution)
    b, _ = on.desired_wrench(d, ref, *on.com_state(d))
    com, _ = on.com_state(d)
    feet = np.array([d.site_xpos[on.idx[leg].site] for leg in on.legs])
    A = np.zeros((6, 12))
    for k in range(4):
        A[0:3, 3 * k:3 * k + 3] = np.eye(3)
        r = feet[k] - com
        A[3:6, 3 * k:3 * k + 3] = [[0, -r[2], r[1]], [r[2], 0, -r[0]], [-r[1], r[0], 0]]
    # the recovery is right: the free forces produce the desired wrench (it is feasible)
    np.testing.assert_allclose(A @ f_free.ravel(), b, atol=0.5)
    S, reg = on.wrench_weight, on.reg

    def cost(x):
        e = A @ x - b
        return float(e @ (S * e) + reg * x @ x)

    base = (bias + _pd(off, d, ref)).ravel()
    JT = np.zeros((12, 12))
    for k in range(4):
        JT[3 * k:3 * k + 3, 3 * k:3 * k + 3] = Jl[k].T
    lim = limit - margin
    Gc = G.reshape(20, 12)
    cons = [{"type": "ineq", "fun": lambda x: -(Gc @ x)[np.arange(20) % 5 != 4]},
            {"type": "ineq", "fun": lambda x: (Gc @ x)[4::5] - on.fz_min},
            {"type": "ineq", "fun": lambda x: 800.0 - (Gc @ x)[4::5]},
            {"type": "ineq", "fun": lambda x: lim - (base - JT @ x)},
            {"type": "ineq", "fun": lambda x: lim + (base - JT @ x)}]
    ref_sol = minimize(cost, f_free.ravel(), constraints=cons, method="SLSQP",
                       options={"ftol": 1e-12, "maxiter": 500})
    assert ref_sol.success
    assert cost(f.ravel()) <= ref_sol.fun * (1 + 1e-3) + 1e-6
    assert cost(f.ravel()) > cost(f_free.ravel())  # the bound did cost some wrench


def _pd(ctrl, d, ref) -> np.ndarray:
    """The tick's joint PD (4, 3) [N m] as WholeBodyController.compute makes it: one
    differential-IK step of each foot in the desired trunk frame."""
    R = d.xmat[ctrl.robot.trunk_body].reshape(3, 3)
    out = np.zeros((4, 3))
    base_d = ref.com_pos - ref.rot @ ctrl.robot.com_offset
    base = d.xpos[ctrl.robot.trunk_body]
    for i, leg in enumerate(ctrl.legs):
        J = np.zeros((3, ctrl.m.nv))
        mujoco.mj_jacSite(ctrl.m, d, J, None, ctrl.idx[leg].site)
        Jl = R.T @ J[:, ctrl.idx[leg].qvel] + 1e-6 * np.eye(3)
        err = (ref.feet_pos[leg] - base_d) @ ref.rot - (d.site_xpos[ctrl.idx[leg].site] - base) @ R
        vrel = (ref.feet_vel[leg] - ref.com_vel) @ ref.rot
        dq = np.clip(np.linalg.solve(Jl, err), -0.3, 0.3)
        qd = np.linalg.solve(Jl, vrel)
        out[i] = ctrl.kp_joint * dq + ctrl.kd_joint * (qd - d.qvel[ctrl.idx[leg].qvel])
    return out
