"""State, actuation and world errors (issue 13) against their configuration: the noise's sample
mean and spread, the drift's growth, the delay in ticks, the motor lag's step response, the
impulse a push delivers, the drawn friction in MuJoCo's model; and same seed, same numbers."""

import math

import mujoco
import numpy as np
import pytest

from locoplan.checks import check_run_config
from locoplan.config import compose_config
from locoplan.errors import ConfigError
from locoplan.experiment.trial import Scenario, run_trial
from locoplan.perturb.world import (
    ActuationParams,
    Actuator,
    ErrorParams,
    Pushes,
    StateErrorParams,
    StateSensor,
    WorldParams,
    control_period,
    control_steps,
    draw_friction,
    error_rng,
)
from locoplan.sim.mujoco_sim import Simulation

DT, N_SUB = 0.001, 4  # [s] physics step, physics steps per control tick (250 Hz)
TICK = DT * N_SUB


@pytest.fixture(scope="module")
def flat():
    cfg = compose_config(["terrain=flat", "planner=nominal"])
    return cfg, Scenario(cfg)


def standing(cfg, sc):
    sim = Simulation(sc.robot, sc.heightmap, sc.sim, np.random.default_rng(0))
    d = sim.d
    d.qvel[:] = np.random.default_rng(1).normal(0.0, 0.3, sim.m.nv)  # a moving robot
    mujoco.mj_forward(sim.m, d)
    return sim


def state_params(**kw):
    return StateErrorParams.from_block(kw)


def rotvec(q_est, q):
    """World-frame rotation vector e with q_est = exp(e) * q (independent of the sensor's code:
    quaternion algebra by hand)."""
    w0, v0 = q[0], -q[1:]  # q^-1
    w1, v1 = q_est[0], q_est[1:]
    w = w1 * w0 - v1 @ v0
    v = w1 * v0 + w0 * v1 + np.cross(v1, v0)
    if w < 0:
        w, v = -w, -v
    s = np.linalg.norm(v)
    return np.zeros(3) if s == 0 else v / s * 2 * math.atan2(s, w)


@pytest.mark.slow
def test_state_noise_has_the_configured_mean_and_spread(flat):
    cfg, sc = flat
    sim = standing(cfg, sc)
    sigma = {"pos": 0.01, "rot": 0.02, "linvel": 0.05, "angvel": 0.1}
    sensor = StateSensor(sim.m, state_params(**{f"{k}_noise": v for k, v in sigma.items()}),
                         error_rng(0, "state"))
    d, n = sim.d, 3000
    errs = {k: np.empty((n, 3)) for k in sigma}
    for i in range(n):
        de = sensor.observe(d)
        assert de is not d
        errs["pos"][i] = de.qpos[0:3] - d.qpos[0:3]
        errs["rot"][i] = rotvec(de.qpos[3:7], d.qpos[3:7])
        errs["linvel"][i] = de.qvel[0:3] - d.qvel[0:3]
        errs["angvel"][i] = de.qvel[3:6] - d.qvel[3:6]
        assert np.array_equal(de.qpos[7:], d.qpos[7:]) and np.array_equal(de.qvel[6:], d.qvel[6:])
    for k, s in sigma.items():
        e = errs[k]
        # per component: mean within 4 standard errors of 0, std within 6 % of sigma
        assert np.all(np.abs(e.mean(axis=0)) < 4 * s / math.sqrt(n)), k
        assert np.allclose(e.std(axis=0), s, rtol=0.06), (k, e.std(axis=0))
        assert math.isclose(sensor.summary()[f"{k}_rms"], s * math.sqrt(3), rel_tol=0.05)


@pytest.mark.slow
def test_state_drift_grows_as_configured(flat):
    cfg, sc = flat
    sim = standing(cfg, sc)
    d = sim.d
    rate = np.array([0.02, -0.01, 0.005])
    walk = StateSensor(sim.m, state_params(linvel_drift=0.05), error_rng(0, "state"))
    line = StateSensor(sim.m, state_params(pos_drift_rate=rate.tolist()), error_rng(0, "state"))
    n = 4000
    t = np.arange(n) * TICK
    e_walk, e_line = np.empty((n, 3)), np.empty((n, 3))
    for i in range(n):
        d.time = t[i]
        e_walk[i] = walk.observe(d).qvel[0:3] - d.qvel[0:3]
        e_line[i] = line.observe(d).qpos[0:3] - d.qpos[0:3]
    # the constant rate: a straight line from 0 with the configured slope
    slope = np.polyfit(t, e_line, 1)
    assert np.allclose(slope[0], rate, rtol=1e-9) and np.allclose(slope[1], 0.0, atol=1e-12)
    # the random walk: independent increments with variance drift^2 dt (std of the walk
    # drift * sqrt(t)); starts at zero
    assert np.array_equal(e_walk[0], np.zeros(3))
    inc = np.diff(e_walk, axis=0)
    assert np.allclose(inc.std(axis=0) / math.sqrt(TICK), 0.05, rtol=0.06)
    assert abs(np.corrcoef(inc[:-1, 0], inc[1:, 0])[0, 1]) < 0.06


def test_the_sensors_data_is_the_full_forward_of_the_perturbed_state(flat):
    """What the controller reads in d_est (frames, Jacobians, CoM, bias forces) equals
    mj_forward of the perturbed qpos/qvel: the cheaper kinematics pass leaves nothing out."""
    cfg, sc = flat
    sim = standing(cfg, sc)
    m, d = sim.m, sim.d
    sensor = StateSensor(sim.m, state_params(pos_noise=0.05, rot_noise=0.1, linvel_noise=0.2,
                                             angvel_noise=0.3), error_rng(3, "state"))
    de = sensor.observe(d)
    ref = mujoco.MjData(m)
    ref.qpos[:], ref.qvel[:] = de.qpos, de.qvel
    mujoco.mj_forward(m, ref)
    for name in ("xpos", "xmat", "xipos", "site_xpos", "subtree_com", "qfrc_bias", "cdof"):
        assert np.allclose(getattr(de, name), getattr(ref, name), atol=1e-12), name
    def jacobians(data):
        out = [np.zeros((3, m.nv)) for _ in range(len(sc.robot.legs) + 1)]
        mujoco.mj_jacSubtreeCom(m, data, out[0], sc.robot.trunk_body)
        for jac, leg in zip(out[1:], sc.robot.legs, strict=True):
            mujoco.mj_jacSite(m, data, jac, None, sc.robot.leg_index[leg].site)
        return out

    for a, b in zip(jacobians(de), jacobians(ref), strict=True):
        assert np.allclose(a, b, atol=1e-12)
    # and the truth is untouched: d still its own forward
    assert not np.allclose(de.qpos[0:3], d.qpos[0:3])


def test_state_errors_off_hand_back_the_true_data(flat):
    cfg, sc = flat
    sim = standing(cfg, sc)
    sensor = StateSensor(sim.m, state_params(), error_rng(0, "state"))
    assert sensor.observe(sim.d) is sim.d and sensor.d_est is None


def actuator(rng_seed=0, **kw):
    return Actuator(ActuationParams.from_block(kw), 12, N_SUB, DT, 150.0,
                    error_rng(rng_seed, "actuation"))


def test_a_torque_step_reaches_the_joints_exactly_k_ticks_later():
    act = actuator(delay=0.008)  # 2 ticks at 250 Hz
    out = []
    for tick in range(10):
        cmd = np.full(12, 10.0 if tick >= 4 else 1.0)
        out.append(act.apply(cmd)[0])
    out = np.array(out)
    assert act.summary()["delay_ticks"] == 2
    assert np.all(out[:6] == 1.0) and np.all(out[6:] == 10.0)  # commanded at 4, applied at 6


@pytest.mark.parametrize(("rate", "dt", "steps"), [(250, 0.001, 4), (500, 0.002, 1),
                                                   (100, 0.0005, 20)])
def test_the_control_tick_is_whole_physics_steps_of_the_checked_parameters(rate, dt, steps):
    """controller.rate and sim.dt as the scenario checked them: steps per tick, and the tick
    [s] as those steps (not 1 / rate: the physics runs whole steps)."""
    sim, ctrl = check_run_config(compose_config(["terrain=flat", f"controller.rate={rate}",
                                                 f"sim.dt={dt}"]))
    assert control_steps(sim, ctrl) == steps
    assert control_period(sim, ctrl) == steps * dt


@pytest.mark.slow
def test_a_delay_that_is_not_whole_ticks_is_an_error():
    cfg = compose_config(["terrain=flat", "errors.actuation.delay=0.005"])
    with pytest.raises(ConfigError, match=r"errors.actuation.delay.*whole number"):
        ErrorParams.from_config(cfg, control_period(*check_run_config(cfg)))


def test_the_motor_lag_reaches_63_percent_at_its_time_constant():
    tau_c = 0.02  # [s] = 20 physics steps
    act = actuator(bandwidth=1 / (2 * math.pi * tau_c))
    rows = [act.apply(np.zeros(12))]  # steady state at 0
    for _ in range(15):
        rows.append(act.apply(np.full(12, 100.0)))
    y = np.concatenate(rows[1:])[:, 0]  # one row per physics step after the step
    t = np.arange(1, len(y) + 1) * DT
    assert np.allclose(y, 100.0 * (1 - np.exp(-t / tau_c)), rtol=0, atol=1e-9)
    assert math.isclose(y[19], 100.0 * (1 - math.exp(-1)), rel_tol=1e-12)  # t = tau: 63.2 %


def test_torque_noise_has_the_configured_spread_and_respects_the_limit():
    act = actuator(torque_noise=3.0)
    cmd = np.linspace(-150.0, 150.0, 12)  # the ends at the limit
    out = np.array([act.apply(cmd) for _ in range(2000)])
    noise = out[:, 1:-1] - cmd[1:-1]
    assert abs(noise.mean()) < 4 * 3.0 / math.sqrt(noise.size)
    assert math.isclose(noise.std(), 3.0, rel_tol=0.03)
    assert np.abs(out).max() <= 150.0 and (out[:, -1] < 150.0).any()
    assert math.isclose(act.summary()["torque_noise_rms"], 3.0, rel_tol=0.03)


def test_a_push_delivers_its_impulse_to_the_robots_momentum(flat):
    """Free-floating robot, gravity off, nothing touching: the change of its total linear
    momentum over the pushes is the sum of the impulses (and nothing else moves it)."""
    cfg, sc = flat
    sim = standing(cfg, sc)
    m, d = sim.m, sim.d
    m.opt.gravity[:] = 0.0
    d.qpos[2] += 1.0
    d.qvel[:] = 0.0
    mujoco.mj_forward(m, d)
    params = WorldParams.from_block({"push_impulse": 20.0, "push_impulse_min": 10.0,
                                     "push_yaw_min": 0.5, "push_yaw_max": 2.0,
                                     "push_interval": 0.5})
    pushes = Pushes(params, sc.robot.trunk_body, 0.2, 1.7, TICK, error_rng(0, "push"))
    assert len(pushes.schedule) == 3  # one per interval of [0.2, 1.7]
    for i, p in enumerate(pushes.schedule):
        mag, yaw = np.linalg.norm(p.impulse), math.atan2(p.impulse[1], p.impulse[0])
        assert 10.0 <= mag <= 20.0 and 0.5 <= yaw <= 2.0 and p.impulse[2] == 0.0
        assert 0.2 + 0.5 * i - TICK / 2 <= p.t <= 0.2 + 0.5 * (i + 1) + TICK / 2
        assert p.duration == pytest.approx(0.1)
    mass = float(m.body_subtreemass[sc.robot.trunk_body])

    def momentum():
        mujoco.mj_subtreeVel(m, d)
        return mass * d.subtree_linvel[sc.robot.trunk_body].copy()

    p0 = momentum()
    seen = []
    while sim.time < 1.8 - 1e-9:  # every push has ended (the last starts before 1.7 s)
        pushes.apply(d, sim.time)
        sim.step(np.zeros(m.nu), N_SUB)
        seen.append(momentum())
        assert d.ncon == 0
    delivered = pushes.delivered(sim.time)
    total = np.sum([p["impulse"] for p in delivered], axis=0)
    assert len(delivered) == 3 and [p["t"] for p in delivered] == [p.t for p in pushes.schedule]
    # (to the integrator's O(dt) error: MuJoCo conserves M qvel only to first order while the
    # pushed robot's joints move: 5e-5 of the impulse here)
    assert np.allclose(momentum() - p0, total, rtol=0, atol=1e-3 * np.linalg.norm(total))
    # while a push is on, momentum grows at the force impulse/duration
    first = pushes.schedule[0]
    k = round(first.t / TICK)
    rate = (seen[k + 5] - seen[k + 4]) / TICK
    force = first.impulse / first.duration
    assert np.allclose(rate, force, rtol=0, atol=1e-3 * np.linalg.norm(force))


def test_friction_is_drawn_in_its_range_and_simulated(flat):
    _, sc = flat
    params = WorldParams.from_block({"friction_range": [0.3, 0.5]})
    draws = [draw_friction(params, error_rng(s, "friction")) for s in range(50)]
    assert all(0.3 <= mu <= 0.5 for mu in draws) and len(set(draws)) == 50
    assert draws[7] == draw_friction(params, error_rng(7, "friction"))
    sim = Simulation(sc.robot, sc.heightmap, sc.sim, np.random.default_rng(0), friction=draws[0])
    assert sim.m.geom("terrain").friction[0] == draws[0]
    assert draw_friction(WorldParams.from_block({}), error_rng(0, "friction")) is None


@pytest.mark.parametrize("override, key", [
    ("errors.state.pos_noise=-0.1", "errors.state.pos_noise"),
    ("errors.state.pos_drift_rate=[0.1,0]", "errors.state.pos_drift_rate"),
    ("errors.actuation.bandwidth=0", "errors.actuation.bandwidth"),
    ("errors.world.friction_range=[0.9,0.5]", "errors.world.friction_range"),
    ("errors.world.push_impulse_min=30", "errors.world.push_impulse_min"),
    ("errors.world.push_interval=0.05", "errors.world.push_interval"),
    ("+errors.world.push_count=3", "errors.world.push_count"),
])
@pytest.mark.slow
def test_bad_error_values_name_the_key(override, key):
    cfg = compose_config(["terrain=flat", override])
    with pytest.raises(ConfigError) as exc:
        ErrorParams.from_config(cfg, control_period(*check_run_config(cfg)))
    assert exc.value.what == key and "\n" not in str(exc.value)


ALL_ON = [  # (a 4 ms delay spins a joint past the speed limit in the first 10 ms: tolerated)
    "terrain=flat", "planner=nominal", "sim.max_time=1.6", "seed=4",
    "scoring.joint_speed_tolerance=100",
    "errors.state.pos_noise=0.002", "errors.state.rot_noise=0.002",
    "errors.state.linvel_noise=0.01", "errors.state.angvel_noise=0.02",
    "errors.state.pos_drift=0.002", "errors.state.pos_drift_rate=[0.001,0,0]",
    "errors.actuation.torque_noise=1.0", "errors.actuation.delay=0.004",
    "errors.actuation.bandwidth=50", "errors.world.push_impulse=5",
    "errors.world.push_interval=0.3", "errors.world.friction_range=[0.5,0.9]",
]


@pytest.mark.slow
def test_every_error_model_on_same_seed_same_numbers():
    cfg = compose_config(ALL_ON)
    a, b = run_trial(cfg), run_trial(cfg)
    assert np.array_equal(a["_com_path"], b["_com_path"])
    assert a["errors"] == b["errors"] and a["distance_m"] == b["distance_m"]
    err = a["errors"]
    assert 0.5 <= err["friction"] <= 0.9 and err["controller_friction"] == 0.7
    assert err["delay_ticks"] == 1 and err["motor_bandwidth_hz"] == 50
    # one push in each 0.3 s window of the walk [1.0, sim_time) that has started
    assert [int((p["t"] - 1.0) // 0.3) for p in err["pushes"]] == list(range(len(err["pushes"])))
    assert err["pushes"] and err["pushes"][-1]["t"] < a["sim_time_s"]
    assert err["pos_rms"] > 0 and err["torque_noise_rms"] > 0


def test_the_servo_loops_command_reaches_the_joints_k_ticks_later_and_its_torque_is_the_pd():
    act = actuator(delay=0.008)  # 2 ticks
    cmds = [np.full((3, 12), float(i)) for i in range(6)]
    assert [act.delayed(c)[0, 0] for c in cmds] == [0, 0, 0, 1, 2, 3]
    lag = actuator(bandwidth=1 / (2 * math.pi * 0.02))  # the per-step clip and motor lag
    y = [lag.step_torque(np.full(12, 400.0))[0] for _ in range(3)]
    assert y == [150.0, 150.0, 150.0]  # the lag starts at the clipped input and holds it
    ramp = actuator(bandwidth=1 / (2 * math.pi * 0.02))
    ramp.step_torque(np.zeros(12))
    z = ramp.step_torque(np.full(12, 100.0))[0]
    assert math.isclose(z, 100.0 * (1 - math.exp(-DT / 0.02)), rel_tol=1e-12)


def servo_trial(servo, delay, seconds=2.6):
    return run_trial(compose_config([
        "terrain=flat", "planner=nominal", f"sim.max_time={seconds}",
        f"controller.servo_loop={str(servo).lower()}", f"errors.actuation.delay={delay}"]))


@pytest.mark.slow
def test_a_12_ms_delay_spins_a_knee_past_its_speed_limit_unless_the_pd_runs_at_1_khz():
    # With the joint PD in the torque held over a 4 ms tick, its damping overshoots the light
    # lower leg within a tick; one tick of delay more and the swing knee oscillates at the
    # first lift-off. Closed at every physics step on the joints' own encoders it does not.
    held = servo_trial(False, 0.012)
    assert held["reason"] == "joint_limit" and "kfe" in held["detail"]
    servo = servo_trial(True, 0.012)
    assert servo["reason"] == "timeout" and servo["distance_m"] > 0.15
    assert servo["max_joint_speed_radps"] < 10.0 and servo["errors"]["delay_ticks"] == 3
