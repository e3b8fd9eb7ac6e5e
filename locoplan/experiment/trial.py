"""One trial: plan and walk a scenario in MuJoCo, return its numbers (trial.json).

The receding-horizon loop: at each phase start the planner plans the horizon from the
simulator's state as the controller reads it (state estimation is out of scope: the truth, or
with errors.state on the truth plus seeded noise and drift, locoplan/perturb/world.py), the
executor turns the first phase into references at the control rate, the whole-body controller
turns them into torques (through errors.actuation's delay, noise and motor lag when on), MuJoCo
steps at 1 kHz (errors.world's pushes on the trunk, its drawn friction); at the phase end the swing
foot's touch-down is recorded and the planner replans.

Map errors (``errors.map``, locoplan/perturb/map.py): the planner, its cost map, the
executor's swing clearance and the contact normals (a plane fitted to the perceived map) read
the perceived map (``Scenario.map``), rebuilt at the replans; the simulator and the outcome
monitor (gaps, falls, the goal) read the true one (``Scenario.heightmap``).
"""

from __future__ import annotations

import time
from dataclasses import replace
from pathlib import Path

import numpy as np

from locoplan.control.executor import PhaseExecutor
from locoplan.control.wbc import WholeBodyController
from locoplan.experiment.artifacts import keep_trial_files
from locoplan.experiment.outcome import OutcomeMonitor, ScoringParams
from locoplan.experiment.status import Reason
from locoplan.outdir import write_npz
from locoplan.perturb.map import write_map_picture
from locoplan.perturb.world import (
    Actuator,
    Pushes,
    StateSensor,
    control_steps,
    draw_friction,
    error_rng,
)
from locoplan.planning.plan import Phase, PhasePlan, PlanState
from locoplan.planning.rollout import (
    first_support_point,
    footholds_in_holes,
    plan_violations,
    planner_weights,
)
from locoplan.scenario import Scenario
from locoplan.sim.mujoco_sim import Simulation, SimulationDiverged

__all__ = ["Scenario", "controller_friction", "run_trial", "validate_config"]


def validate_config(cfg, parts: dict | None = None) -> None:
    """The checks ``locoplan plan`` makes before simulating: build the scenario (terrain with the
    config's seed, cost map, robot model, gait, planner). Raises a LocoplanError on bad input.
    A sweep calls it, as ``run_trial.validate``, on every grid point before anything runs, with
    one ``parts`` for the grid (:class:`Scenario`): each distinct terrain, robot and cost map is
    built once, the per-point rest (config checks, gait, planner, errors, scoring) for every
    point."""
    Scenario(cfg, parts)
    ScoringParams.from_config(cfg)


def controller_friction(sc: Scenario) -> float:
    """The friction cones' mu: ``controller.friction``, or the terrain's ``sim.friction`` (the
    simulator's) when that is null (the scenario's checked parameters)."""
    return sc.controller.cone_friction(sc.sim.friction)


def _percentile(xs: list[float], q: float) -> float:
    return float(np.percentile(xs, q)) if xs else float("nan")


def _servo_steps(sim: Simulation, ctrl: WholeBodyController, motors: Actuator,
                 n_sub: int) -> None:
    """One control tick with the servo loop (controller.servo_loop): the tick's command
    (feed-forward torques, joint references) reaches the joints ``errors.actuation.delay``
    later; at every physics step the joint PD closes on the joints' own state; the torque noise
    is drawn per tick, the clip and the motor lag act per step."""
    cmd = motors.delayed(ctrl.command)
    noise = motors.tick_noise()
    peak = np.zeros(sim.m.nu)

    def torque(d) -> np.ndarray:
        u = ctrl.servo_torque(d, cmd)
        np.copyto(peak, u, where=np.abs(u) > np.abs(peak))
        return motors.step_torque(u + noise)

    sim.step_each(torque, n_sub)
    ctrl.record_demand(peak)


def run_trial(cfg, out_dir: Path | None = None, scenario: Scenario | None = None) -> dict:
    """Run one trial; return the trial.json dict. Writes trajectory.npz into out_dir if given."""
    wall0 = time.perf_counter()
    sc = scenario or Scenario(cfg)
    scoring = ScoringParams.from_config(cfg)
    robot, hm, gait, seen = sc.robot, sc.heightmap, sc.gait, sc.map
    errs, seed = sc.errors, int(cfg.seed)
    mu = draw_friction(errs.world, error_rng(seed, "friction"))  # None: sim.friction
    sim = Simulation(robot, hm, sc.sim, sc.rng, friction=mu)
    # The controller's cones keep their configured mu: it does not know a drawn one.
    ctrl = WholeBodyController(robot, sim.m, sc.controller, friction=controller_friction(sc))
    dt = sc.sim.dt
    n_sub = control_steps(sc.sim, sc.controller)
    control_dt = n_sub * dt
    monitor = OutcomeMonitor(sim.m, robot, hm, sc.sim, scoring, control_dt=control_dt)
    d = sim.d
    settle = sc.sim.settle_time
    # What the controller and planner read (obs: d itself when errors.state is off); the
    # physics, the outcome monitor, the log and the scores read the truth, d.
    sensor = StateSensor(sim.m, errs.state, error_rng(seed, "state"))
    motors = Actuator(errs.actuation, sim.m.nu, n_sub, dt, robot.torque_limit,
                      error_rng(seed, "actuation"))
    pushes = Pushes(errs.world, robot.trunk_body, settle, sc.sim.max_time, control_dt,
                    error_rng(seed, "push"))
    obs = sensor.observe(d)
    feet0 = {leg: obs.site_xpos[robot.leg_index[leg].site].copy() for leg in robot.legs}
    ex = PhaseExecutor(robot, hm, gait, sc.controller, feet0,
                       sc.planner.stability_margin)
    # its swing clears, and its contact normals come from, the perceived map (the truth itself
    # without errors.map)
    ex.set_map(seen.heightmap, true_map=seen.heightmap is hm)
    com0, _ = ctrl.com_state(obs)
    start_x = float(d.subtree_com[robot.trunk_body][0])  # the truth
    lateral = float(hm.start[1])

    plans: list[PhasePlan] = []
    touchdowns: list[tuple[str, np.ndarray]] = []
    touchdown_t: list[float] = []  # [s] when each of touchdowns landed
    foothold_err: list[float] = []  # [m] horizontal planned-vs-actual touch-down distance
    planning_ms: list[float] = []
    log: dict[str, list] = {k: [] for k in ("time", "qpos", "qvel", "contacts", "com", "feet")}
    sites = np.array([robot.leg_index[leg].site for leg in robot.legs])
    ctrl_ms: list[float] = []
    reason = None
    landed = None
    true_feet: dict[str, np.ndarray] = {}  # [m] where each foot truly landed (foot centre)
    # Standing phase: a zero-length-swing "stance" reference at the initial CoM.
    stand = Phase(
        index=-1, swing_leg=None, t_start=0.0, duration=settle, com0=com0[:2].copy(),
        vel0=np.zeros(2), cop0=com0[:2].copy(), cop_shift=np.zeros(2),
        height=robot.com_height, foothold=None,
        stance={k: v - [0, 0, robot.foot_radius] for k, v in feet0.items()},
    )
    shift_to = first_support_point(gait, stand.stance, sc.planner.stability_margin)
    ex.stand(stand, shift_to)
    phase_end = settle
    cop = shift_to.copy()
    k_next = 0
    com_now = ctrl.com_state(obs)
    try:
        while reason is None:
            t = sim.time
            if t >= phase_end - 1e-9:
                if ex.active.index < 0:  # standing is over: take the settled feet as stance
                    for leg in robot.legs:
                        ex.touchdown(leg, obs.site_xpos[robot.leg_index[leg].site])
                        true_feet[leg] = d.site_xpos[robot.leg_index[leg].site].copy()
                        monitor.set_foot_reference(leg, true_feet[leg][2] - robot.foot_radius)
                reach_until = ex.end_or_reach(t)  # a swing foot not down yet keeps reaching
                if reach_until is not None:
                    phase_end = reach_until
                    continue
                sw = ex.active.swing_leg
                if sw is not None:
                    if ex.touched_at is None:
                        ex.touchdown(sw, obs.site_xpos[robot.leg_index[sw].site])
                        true_feet[sw] = d.site_xpos[robot.leg_index[sw].site].copy()
                    contact = true_feet[sw] - [0, 0, robot.foot_radius]
                    touchdowns.append((sw, contact))
                    touchdown_t.append(t if ex.touched_at is None else float(ex.touched_at))
                    planned = ex.active.foothold
                    assert planned is not None  # a swing phase has a foothold
                    foothold_err.append(float(np.linalg.norm(contact[:2] - planned[:2])))
                    landed = sw
                else:
                    landed = None
                com, vcom = ctrl.com_state(obs)
                state = PlanState(
                    t=t, com=com[:2].copy(), com_vel=vcom[:2].copy(), cop=cop,
                    feet=ex.contact_points(), phase=k_next, yaw=0.0, lateral_ref=lateral,
                )
                if seen.observe(com[:2]):  # the map was rebuilt: plan and step on it
                    sc.planner.set_map(seen.heightmap, seen.costmap)
                    ex.set_map(seen.heightmap, true_map=seen.heightmap is hm)
                plan = sc.planner.plan(state)
                plans.append(plan)
                planning_ms.append(plan.planning_ms)
                ph = replace(plan.current, t_start=t)
                if ph.swing_leg is not None:  # its lift-off ground and its planned foothold
                    assert ph.foothold is not None  # a swing phase has a foothold
                    lift = true_feet.get(ph.swing_leg, ex.feet[ph.swing_leg])  # the truth
                    monitor.set_foot_reference(ph.swing_leg, lift[2] - robot.foot_radius,
                                               float(ph.foothold[2]))
                ex.start_phase(ph, landed)
                phase_end = t + ph.duration
                cop = ph.cop0 + ph.cop_shift
                k_next = ph.index + 1
            t0 = time.perf_counter()
            nxt = gait.swing_leg(k_next)
            ref = ex.reference(t, nxt)
            tau = ctrl.compute(obs, ref, com_now)
            ctrl_ms.append((time.perf_counter() - t0) * 1e3)
            pushes.apply(d, t)
            if ctrl.servo:
                _servo_steps(sim, ctrl, motors, n_sub)
            else:
                sim.step(motors.apply(tau), n_sub)
            obs = sensor.observe(d)
            com_now = ctrl.com_state(obs)
            com = com_now[0] if obs is d else d.subtree_com[robot.trunk_body].copy()  # truth
            log["time"].append(sim.time)
            log["qpos"].append(d.qpos.copy())
            log["qvel"].append(d.qvel.copy())
            log["com"].append(com)
            log["feet"].append(d.site_xpos[sites])
            fc = monitor.foot_contacts(d)
            sw = ex.active.swing_leg
            # (a landed swing foot is not read again: observe_swing would ignore it)
            if sw is not None and ex.touched_at is None and ex.observe_swing(
                    sim.time, fc[sw], obs.site_xpos[robot.leg_index[sw].site]):
                true_feet[sw] = d.site_xpos[robot.leg_index[sw].site].copy()  # it landed
                if ex.reaching:
                    phase_end = sim.time  # landed while reaching down: next phase now
            log["contacts"].append([fc[leg] for leg in robot.legs])
            reason = monitor.check(d, float(com[0]), ctrl.demanded)
    except SimulationDiverged as exc:
        reason = Reason.DIVERGED
        monitor.detail = exc.what
    wall = time.perf_counter() - wall0
    com, _ = ctrl.com_state(d)
    distance = float(com[0] - start_x)
    walk_time = sim.time - settle
    result = {
        "success": reason == Reason.REACHED_GOAL,
        "reason": reason,
        "detail": monitor.detail,
        "distance_m": distance,
        "sim_time_s": float(sim.time),
        "mean_velocity_mps": distance / walk_time if walk_time > 0 else 0.0,
        "wall_time_s": wall,
        "real_time_factor": float(sim.time) / wall,
        "planning_ms_p50": _percentile(planning_ms, 50),
        "planning_ms_p95": _percentile(planning_ms, 95),
        "control_ms_p50": _percentile(ctrl_ms, 50),
        "torque_limit_hits": ctrl.stats.torque_clipped,
        "qp_failures": ctrl.stats.qp_failures,
        # ticks that solved the torque-bounded force QP, and of them those it had no solution
        "torque_resolves": ctrl.stats.torque_resolves,
        "torque_infeasible": ctrl.stats.torque_infeasible,
        # physics steps the joint limiter pushed a joint back from its stop or slowed it
        "limiter_steps": ctrl.stats.limiter_steps,
        "replans": len(planning_ms),
        "foothold_error_mean_m": float(np.mean(foothold_err)) if foothold_err else float("nan"),
        "foothold_error_max_m": float(np.max(foothold_err)) if foothold_err else float("nan"),
        "step_reflexes": ex.reflexes,
        "hfe_guard_ticks": ex.guarded,  # control ticks the swing's HFE guard lowered the foot
        "stance_guard_ticks": ex.lowered,  # control ticks the trunk was lowered to keep reach
        **footholds_in_holes(hm, plans),  # planned footholds on hole ground (a planning fault)
        # the chosen plans' soft-constraint violations as the planner priced them
        **plan_violations(plans, planner_weights(sc.planner)),
        **monitor.summary(),
        **seen.summary(),
        "errors": {
            "friction": float(sim.m.geom("terrain").friction[0]),  # the simulator's mu
            "controller_friction": ctrl.mu,                         # the cones' mu
            "pushes": pushes.delivered(float(sim.time)),
            **sensor.summary(),
            **motors.summary(),
        },
        "seed": int(cfg.seed),
    }
    com_path = np.array(log["com"])
    if out_dir is not None:
        out_dir = Path(out_dir)
        write_npz(  # atomically: a full disk leaves no truncated archive
            out_dir / "trajectory.npz",
            time=np.array(log["time"]),
            base_pos=np.array(log["qpos"])[:, 0:3] if log["qpos"] else np.zeros((0, 3)),
            base_quat=np.array(log["qpos"])[:, 3:7] if log["qpos"] else np.zeros((0, 4)),
            base_linvel=np.array(log["qvel"])[:, 0:3] if log["qvel"] else np.zeros((0, 3)),
            base_angvel=np.array(log["qvel"])[:, 3:6] if log["qvel"] else np.zeros((0, 3)),
            joint_pos=np.array(log["qpos"])[:, 7:] if log["qpos"] else np.zeros((0, 12)),
            foot_contacts=np.array(log["contacts"], dtype=bool),
            com=com_path,
            legs=np.array(robot.legs),
            foot_pos=np.array(log["feet"]).reshape(-1, len(robot.legs), 3),
            foot_radius=float(robot.foot_radius),
            touchdown_time=np.array(touchdown_t, dtype=float),
            touchdown_leg=np.array([leg for leg, _ in touchdowns], dtype=str),
            touchdown_pos=np.array([c for _, c in touchdowns], dtype=float).reshape(-1, 3),
        )
        if seen.differs():  # the last map the planner saw, for trial.png (and locoplan show)
            sm = seen.heightmap
            write_npz(out_dir / "map_seen.npz", z=sm.z, resolution=sm.resolution,
                      origin=np.array(sm.origin, float))
            write_map_picture(out_dir / "map_seen.png", hm, seen.heightmap, com_path)
    result["_plans"] = plans
    result["_control_ms"] = ctrl_ms
    result["_com_path"] = com_path
    result["_scenario"] = sc
    return result


run_trial.validate = validate_config  # type: ignore[attr-defined]  # see validate_config
run_trial.keep = keep_trial_files  # type: ignore[attr-defined]  # what sweep --keep keeps
