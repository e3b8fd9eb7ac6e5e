"""sim.*, controller.*, scoring.* and the planners' values that pass the type check but
no trial can run with: each is a one-line error naming the key before anything is built (issue
11); the typed parameters built from good ones hold the config's values."""

from __future__ import annotations

import io
import math
import subprocess
import sys

import pytest
from omegaconf import OmegaConf

from locoplan.checks import check_run_config
from locoplan.config import compose_config, with_values
from locoplan.control.params import ControllerParams
from locoplan.errors import ConfigError
from locoplan.experiment.outcome import ScoringParams
from locoplan.planning.nominal import NominalParams
from locoplan.planning.params import CoupledParams
from locoplan.sim.mujoco_sim import SimParams

BAD = [
    ("sim.dt=0", "sim.dt 0: expected a positive number [s]"),
    ("sim.max_time=-1", "sim.max_time -1: expected a positive number [s]"),
    ("sim.settle_time=70", "sim.settle_time 70: expected at most sim.max_time (60 s)"),
    ("sim.friction=-0.5", "sim.friction -0.5: expected a positive number"),
    ("controller.friction=0", "controller.friction 0: expected a positive number"),
    ("controller.rate=0", "controller.rate 0: expected a positive number [Hz]"),
    ("controller.rate=300", ("controller.rate 300: expected a rate whose period is a whole "
                             "number of sim.dt = 0.001 s steps (e.g. 1000, 500, 250, 200, 125, "
                             "100 Hz)")),
    ("controller.rate=2000", "controller.rate 2000: expected a rate whose period is a whole"),
    ("controller.kp_pos=[1,2]", "controller.kp_pos [1, 2]: expected a list of 3 numbers >= 0"),
    ("controller.kd_rot=[1,-2,3]", "controller.kd_rot [1, -2, 3]: expected a list of 3 numbers"),
    ("controller.kd_swing=-20", "controller.kd_swing -20: expected a number >= 0"),
    ("controller.fz_max=5", "controller.fz_max 5: expected more than controller.fz_min (10 N)"),
    ("controller.early_touchdown=1.5", "controller.early_touchdown 1.5: expected a fraction"),
]


@pytest.mark.slow
def test_the_shipped_config_and_whole_step_rates_pass():
    check_run_config(compose_config([]))
    for rate in (1000, 500, 250, 200, 125, 100):
        check_run_config(compose_config(["terrain=flat", f"controller.rate={rate}"]))


SCORING_BAD = [
    ("scoring.torque_tolerance_s=-1", "scoring.torque_tolerance_s -1: expected a number >= 0 [s] "
                                      "or null"),
    ("scoring.knee_radius=-0.06", "scoring.knee_radius -0.06: expected a number >= 0 [m] or null"),
    ("scoring.joint_speed_limit=nan", "scoring.joint_speed_limit nan: expected a number >= 0"),
    ("++scoring.torque_tolerence_s=0.1", "scoring.torque_tolerence_s: unknown key; known: "
                                         "torque_tolerance_s, joint_range_tolerance"),
]


def test_scoring_null_is_a_limit_that_never_ends_a_trial_and_a_margin_of_0():
    cfg = compose_config(["terrain=flat", "scoring.torque_tolerance_s=null",
                          "scoring.knee_radius=null", "scoring.foot_drop_tolerance=0"])
    s = ScoringParams.from_config(cfg)
    assert (s.torque_tolerance_s, s.knee_radius, s.foot_drop_tolerance) == (math.inf, 0.0, 0.0)
    assert s.joint_range_tolerance == cfg.scoring.joint_range_tolerance == 0.01
    assert ScoringParams.from_config(OmegaConf.create({"sim": {}})) == ScoringParams()


def test_the_hole_region_is_switched_off_by_null():
    from locoplan.planning.params import CoupledParams
    on = CoupledParams.from_config(compose_config(["terrain=flat"]).planner)
    off = CoupledParams.from_config(compose_config(["terrain=flat",
                                                    "planner.hole_region=null"]).planner)
    assert on.hole_region == (0.54, 0.28) and off.hole_region is None


def test_the_simulators_parameters_are_the_configs_values():
    cfg = compose_config(["terrain=flat", "sim.dt=0.002", "sim.terrain_geoms=false"])
    p, _ = check_run_config(cfg)
    assert p == SimParams.from_config(cfg)
    assert (p.dt, p.max_time, p.settle_time, p.friction, p.terrain_geoms) == (
        0.002, cfg.sim.max_time, cfg.sim.settle_time, cfg.sim.friction, False)
    assert (p.init_pos_noise, p.init_rot_noise, p.fall_height, p.fall_angle) == tuple(
        cfg.sim[k] for k in ("init_pos_noise", "init_rot_noise", "fall_height", "fall_angle"))


NOMINAL_BAD = [
    ("planner.horizon=0", "planner.horizon 0: expected a whole number of phases >= 1"),
    ("planner.stability_margin=-0.1", "planner.stability_margin -0.1: expected a number >= 0 [m]"),
    ("planner.cop_weight=inf", "planner.cop_weight: expected a finite number, got inf"),
    ("~planner.cop_weight=0.3", "planner.cop_weight: expected a finite number, got None"),
    ("+planner.cop_wieght=0.3", "planner.cop_wieght: unknown key; known: name, horizon, "),
]


def test_the_nominal_planners_parameters_are_the_configs_values():
    cfg = compose_config(["terrain=flat", "planner=nominal", "planner.horizon=4"])
    assert NominalParams.from_config(cfg.planner) == NominalParams(
        4, cfg.planner.stability_margin, cfg.planner.cop_weight)


def _same_values(params, block: dict) -> None:
    """Each key of a config block is the params field of that name: the same value and type,
    a list as a tuple of floats."""
    for key, value in block.items():
        got = getattr(params, key)
        if isinstance(value, list):
            assert isinstance(got, tuple) and all(type(x) is float for x in got), key
            assert list(got) == value, key
        else:
            assert got == value and type(got) is type(value), key


CONTROLLER_BAD = [  # one per kind of fault, and each kind of key
    ("controller.kp_joint=-1", "controller.kp_joint -1: expected a number >= 0"),
    ("controller.kp_swing=nan", "controller.kp_swing: expected a finite number, got nan"),
    ("controller.kd_joint=inf", "controller.kd_joint: expected a finite number, got inf"),
    ("controller.kd_pos=[1,2,3,4]", "controller.kd_pos [1, 2, 3, 4]: expected a list of 3 "
                                    "numbers >= 0 (x, y, z)"),
    ("controller.kp_rot=[1,nan,3]", "controller.kp_rot [1, nan, 3]: expected a list of 3"),
    ("++controller.kp_joitn=100", "controller.kp_joitn: unknown key; known: name, rate, "
                                  "friction"),
    ("~controller.kd_swing=20.0", "controller.kd_swing: expected a finite number, got None"),
    ("controller.fz_min=-1", "controller.fz_min -1: expected a number >= 0 [N]"),
    ("controller.force_reg=-0.1", "controller.force_reg -0.1: expected a number >= 0"),
    ("controller.load_ramp=0", "controller.load_ramp 0: expected a positive number [s]"),
    ("controller.attitude_follow=1.5", "controller.attitude_follow 1.5: expected a fraction "
                                       "between 0 and 1"),
    ("controller.late_reach_down=-0.01", "controller.late_reach_down -0.01: expected a number "
                                         ">= 0 [m]"),
    ("controller.late_reach_time=-1", "controller.late_reach_time -1: expected a number >= 0"),
    ("controller.normal_window=0", "controller.normal_window 0: expected a positive number [m]"),
    ("controller.normal_band=-0.04", "controller.normal_band -0.04: expected a number >= 0"),
    ("controller.swing_hfe_margin=-0.05", "controller.swing_hfe_margin -0.05: expected a "
                                          "number >= 0 [rad] or null"),
    ("controller.apex_window=[0.65,0.35]", "controller.apex_window [0.65, 0.35]: expected "
                                           "[start, end]"),
    ("controller.apex_window=[0.0,0.5]", "controller.apex_window [0.0, 0.5]: expected"),
    ("controller.apex_window=[0.5]", "controller.apex_window [0.5]: expected [start, end]"),
    ("controller.swing_clearance=-0.03", "controller.swing_clearance -0.03: expected a number"),
    ("controller.swing_apex_extra=-1", "controller.swing_apex_extra -1: expected a number"),
    ("controller.swing_noise_sigmas=-3", "controller.swing_noise_sigmas -3: expected a number "
                                         ">= 0"),
    ("controller.stance_reach=0", "controller.stance_reach 0: expected a positive number [m] "
                                  "or null"),
    ("controller.stance_rise_rate=0", "controller.stance_rise_rate 0: expected a positive"),
    ("controller.reflex_lift=-0.05", "controller.reflex_lift -0.05: expected a number >= 0"),
]


def test_a_controller_value_of_the_wrong_kind_is_named():
    """What the override's type check lets no command-line value reach (a config file can)."""
    cfg = compose_config(["terrain=flat"])
    for key, value, message in (
            ("servo_loop", "yes", "controller.servo_loop 'yes': expected true or false"),
            ("kp_pos", 2000.0, "controller.kp_pos 2000.0: expected a list of 3 numbers"),
            ("kp_swing", True, "controller.kp_swing: expected a finite number, got True"),
            ("apex_window", "late", "controller.apex_window 'late': expected [start, end]")):
        with pytest.raises(ConfigError) as err:
            ControllerParams.from_config(with_values(cfg, **{f"controller.{key}": value}), 0.001)
        assert str(err.value).startswith(message), str(err.value)


def test_the_controllers_parameters_are_the_configs_values():
    """Every key of configs/controller/wbc.yaml is a field holding its value (vectors as
    tuples of floats); a nullable key set to null or absent is None."""
    cfg = compose_config(["terrain=flat", "controller.kp_pos=[1,2,3]",
                          "controller.stance_reach=null", "controller.friction=0.5",
                          "~controller.swing_hfe_margin=0.05"])
    _, p = check_run_config(cfg)
    assert p == ControllerParams.from_config(cfg, cfg.sim.dt)
    block = OmegaConf.to_container(cfg.controller)
    assert isinstance(block, dict) and "swing_hfe_margin" not in block
    assert sorted(block) == sorted(set(vars(p)) - {"swing_hfe_margin"})
    _same_values(p, block)
    assert p.kp_pos == (1.0, 2.0, 3.0) and p.friction == 0.5
    assert p.stance_reach is None and p.swing_hfe_margin is None
    assert p.apex_window == tuple(compose_config([]).controller.apex_window)
    assert ControllerParams.from_config(with_values(cfg, **{"controller.apex_window": None}),
                                        0.001).apex_window is None
    # the cones' mu: the controller's own, or the terrain's when that is null
    assert p.cone_friction(0.9) == 0.5
    _, q = check_run_config(compose_config(["terrain=flat"]))
    assert q.friction is None and q.cone_friction(0.9) == 0.9
    with pytest.raises(AttributeError):
        q.kp_joint = 1.0  # type: ignore[misc]  # frozen


def test_a_controller_config_older_than_its_newest_keys_runs_as_it_did():
    """A trial's config.yaml written before swing_noise_sigmas, stance_reach and
    stance_rise_rate existed (locoplan show and the video rebuild its scenario): no noise
    tolerance, no stance reach guard; a stance_reach without its rise rate is named."""
    old = ["terrain=flat", "~controller.swing_noise_sigmas=3.0", "~controller.stance_reach=0.66",
           "~controller.stance_rise_rate=0.2"]
    cfg = compose_config(old)
    assert not {"swing_noise_sigmas", "stance_reach", "stance_rise_rate"} & set(cfg.controller)
    _, p = check_run_config(cfg)
    assert (p.swing_noise_sigmas, p.stance_reach) == (0.0, None)
    with pytest.raises(ConfigError, match=r"^controller\.stance_rise_rate: expected a finite "
                                          r"number, got None$"):
        check_run_config(compose_config(old[:-2] + old[-1:]))


COUPLED_CONFIGS = ["coupled", "coupled_fixed_T", "coupled_guess", "coupled_small_box",
                   "decoupled", "decoupled_v1"]
"""Every shipped planner config of the CMA-ES planners (configs/planner/, nominal aside)."""

COUPLED_BAD = [  # one per kind of fault, and each kind of key
    ("planner.horizon=0", "planner.horizon 0: expected a whole number of phases >= 1"),
    ("planner.stability_margin=-0.1", "planner.stability_margin -0.1: expected a number >= 0 [m]"),
    ("planner.stability_samples=1", "planner.stability_samples 1: expected a whole number of "
                                    "CoP samples per phase >= 2"),
    ("planner.energy_axes=[1]", "planner.energy_axes [1]: expected a list of 2 numbers >= 0"),
    ("planner.energy_axes=[1,-1]", "planner.energy_axes [1, -1]: expected a list of 2 numbers"),
    ("planner.bounds.swing_T=[0.9,0.35]", "planner.bounds.swing_T [0.9, 0.35]: expected [min, "
                                          "max] [s], two numbers with 0 < min < max"),
    ("planner.bounds.stance_T=[0,0.6]", "planner.bounds.stance_T [0, 0.6]: expected [min, max]"),
    ("planner.bounds.cop_shift=[0.3,0]", "planner.bounds.cop_shift [0.3, 0]: expected a list of "
                                         "2 numbers > 0 [m] (x, y half-widths)"),
    ("planner.bounds.foothold=[0.34]", "planner.bounds.foothold [0.34]: expected a list of 2 "
                                       "numbers > 0 [m] (x, y sizes)"),
    ("planner.pendulum_length=[0.64,0.48]", "planner.pendulum_length [0.64, 0.48]: expected "
                                            "[min, max] [m]"),
    ("planner.foothold_rule=paperr", "planner.foothold_rule 'paperr': expected one of command, "
                                     "neutral, paper"),
    ("planner.foothold_frame=world", "planner.foothold_frame 'world': expected one of "
                                     "reference, com"),
    ("planner.cop_variables=shifts", "planner.cop_variables 'shifts': expected one of shift, dcm"),
    ("planner.foothold_search_step=0", "planner.foothold_search_step 0: expected a positive "
                                       "number [m]"),
    ("planner.swing_speed_max=0", "planner.swing_speed_max 0: expected a positive number [m/s]"),
    ("planner.cadence=[]", "planner.cadence []: expected a non-empty list of numbers > 0"),
    ("planner.cadence=[1.0,0]", "planner.cadence [1.0, 0]: expected a non-empty list of numbers"),
    ("planner.cadence=0.7", "override 'planner.cadence=0.7': expected a list like the default"),
    ("planner.hole_region=[0.54,0]", "planner.hole_region [0.54, 0]: expected a list of 2 "
                                     "numbers > 0 [m] (x, y sizes) or null"),
    ("planner.hole_region=0.5", "override 'planner.hole_region=0.5': expected a list like the "
                                "default"),
    ("gait.sequence=null", "override 'gait.sequence=null': expected a list like the default"),
    ("planner.leg_clearance=-0.01", "planner.leg_clearance -0.01: expected a number >= 0 [m]"),
    ("planner.terrain_threshold=-1", "planner.terrain_threshold -1: expected a number >= 0"),
    ("planner.terrain_gain=inf", "planner.terrain_gain: expected a finite number, got inf"),
    ("~planner.terrain_gain=4.0", "planner.terrain_gain: expected a finite number, got None"),
    ("planner.weights.terrain=nan", "planner.weights.terrain: expected a finite number, got nan"),
    ("planner.weights.energy=-1", "planner.weights.energy -1: expected a number >= 0"),
    ("+planner.weights.velocty=1.0", "planner.weights.velocty: expected a cost term, one of "
                                     "step_duration, "),
    ("planner.cma.popsize=1", "planner.cma.popsize 1: expected a whole number of candidates "
                              ">= 2"),
    ("planner.cma.sigma0=0", "planner.cma.sigma0 0: expected a positive number"),
    ("planner.cma.max_iter=-1", "planner.cma.max_iter -1: expected a whole number of "
                                "generations >= 0"),
    ("planner.cma.patience=0", "planner.cma.patience 0: expected a whole number of generations "
                               ">= 1"),
    ("planner.cma.tol_rel=-1", "planner.cma.tol_rel -1: expected a number >= 0"),
    ("planner.cma.sigma_groups.cop=0", "planner.cma.sigma_groups.cop 0: expected a positive"),
    ("++planner.cma.sigma_groups.durration=1", "planner.cma.sigma_groups.durration: expected a "
                                               "variable group, one of duration, cop, foothold"),
    ("~planner.cma.sigma_groups.cop=0.05", "planner.cma.sigma_groups.cop: missing: expected a "
                                           "positive multiplier of sigma0"),
    ("++planner.horizn=6", "planner.horizn: unknown key; known: name, horizon, free_durations"),
    ("++planner.bounds.swingT=[1,2]", "planner.bounds.swingT: unknown key; known: swing_T, "
                                      "stance_T, cop_shift, foothold"),
    ("++planner.cma.popsiz=3", "planner.cma.popsiz: unknown key; known: popsize, sigma0"),
]


def test_the_decoupled_planners_timing_is_checked():
    cfg = compose_config(["terrain=flat", "planner=decoupled"])
    for key, value, message in (
            ("timing.swing", 0, "planner.timing.swing 0: expected a positive number [s]"),
            ("timing.stance", float("nan"), "planner.timing.stance: expected a finite number"),
            ("timing", 0.5, "planner.timing 0.5: expected a mapping {swing, stance} [s] or null"),
            ("timing", {"swing": 0.5, "stance": 0.2, "stand": 1.0},
             "planner.timing.stand: unknown key; known: swing, stance")):
        with pytest.raises(ConfigError) as err:
            CoupledParams.from_config(with_values(cfg, **{f"planner.{key}": value}).planner)
        assert str(err.value).startswith(message), str(err.value)


def test_a_coupled_planner_value_of_the_wrong_kind_is_named():
    """What the override's type check lets no command-line value reach (a config file can)."""
    cfg = compose_config(["terrain=flat"])
    for key, value, message in (
            ("name", 3, "planner.name 3: expected a string"),
            ("horizon", 6.0, "planner.horizon 6.0: expected a whole number of phases >= 1"),
            ("horizon", True, "planner.horizon True: expected a whole number"),
            ("free_durations", "yes", "planner.free_durations 'yes': expected true or false"),
            ("cma.diagonal", 0, "planner.cma.diagonal 0: expected true or false"),
            ("foothold_rule", 1, "planner.foothold_rule 1: expected one of command"),
            ("bounds.foothold", 0.3, "planner.bounds.foothold 0.3: expected a list of 2"),
            ("pendulum_length", "long", "planner.pendulum_length 'long': expected [min, max]"),
            ("weights", 1.0, "planner.weights 1.0: expected a mapping of step_duration,"),
            ("bounds", None, "planner.bounds None: expected a mapping of swing_T")):
        with pytest.raises(ConfigError) as err:
            CoupledParams.from_config(with_values(cfg, **{f"planner.{key}": value}).planner)
        assert str(err.value).startswith(message), str(err.value)


@pytest.mark.parametrize("name", COUPLED_CONFIGS)
def test_the_coupled_planners_parameters_are_the_configs_values(name):
    """Every key of each shipped CMA-ES planner config is a field holding its value (vectors as
    tuples of floats, bounds as the Boxes, cma as the CMASettings and its sigma groups); a cost
    term absent from the weights weighs 0 in the planner."""
    cfg = compose_config(["terrain=flat", f"planner={name}"])
    p = CoupledParams.from_config(cfg.planner)
    block = OmegaConf.to_container(cfg.planner)
    assert isinstance(block, dict)
    nested = {"timing", "bounds", "weights", "cma"}
    _same_values(p, {k: v for k, v in block.items() if k not in nested})
    assert p.timing == (None if block["timing"] is None else
                        (block["timing"]["swing"], block["timing"]["stance"]))
    for key, value in block["bounds"].items():
        got = getattr(p.bounds, key)
        assert isinstance(got, tuple) and all(type(x) is float for x in got), key
        assert list(got) == value, key
    assert dict(p.weights) == block["weights"] and list(p.weights) == list(block["weights"])
    assert all(type(w) is float for w in p.weights.values())
    cma = dict(block["cma"])
    assert dict(p.sigma_groups) == cma.pop("sigma_groups")
    assert {k: getattr(p.cma, k) for k in cma} == cma
    assert all(type(getattr(p.cma, k)) is type(v) for k, v in cma.items())
    with pytest.raises(AttributeError):
        p.horizon = 1  # type: ignore[misc]  # frozen
    with pytest.raises(TypeError):
        p.weights["energy"] = 2.0  # type: ignore[index]  # read-only


ROBOT_BAD = [
    ("robot.torque_limit=-5", "robot.torque_limit -5: expected a positive number [N m]"),
    ("robot.leg_reach=0", "robot.leg_reach 0: expected a positive number [m]"),
    ("robot.foot_radius=nan", "robot.foot_radius nan: expected a positive number [m]"),
    ("robot.hfe_margin=-1", "robot.hfe_margin -1: expected a number >= 0 [rad]"),
    ("robot.hfe_margin=2", "robot.hfe_margin 2: expected less than half the lf HFE range"),
    ("robot.nominal_q.lh=[0.1,0.2]", "robot.nominal_q.lh [0.1, 0.2]: expected a list of 3 joint"),
]

GAIT_BAD = [
    ("gait.step_height=-0.1", "gait.step_height: expected a height > 0 m, got -0.1"),
    ("gait.step_height=nan", "gait.step_height: expected a height > 0 m, got nan"),
    ("gait.swing_duration=0", "gait.swing_duration: expected a duration > 0 s, got 0"),
    ("gait.velocity=nan", "gait.velocity: expected 0..1 m/s, got nan"),
]


def _load_robot(cfg):
    from locoplan.robot.model import load_robot

    return load_robot(cfg.robot)


def _gait(cfg):
    from locoplan.planning.gait import gait_from_config

    return gait_from_config(cfg.gait)


BUILDERS = {  # each table above: (the group overrides, what builds the checked values)
    "run": (BAD + CONTROLLER_BAD, [], check_run_config),
    "scoring": (SCORING_BAD, [], ScoringParams.from_config),
    "nominal": (NOMINAL_BAD, ["planner=nominal"], lambda cfg: NominalParams.from_config(
        cfg.planner)),
    "coupled": (COUPLED_BAD, [], lambda cfg: CoupledParams.from_config(cfg.planner)),
    "robot": (ROBOT_BAD, [], _load_robot),
    "gait": (GAIT_BAD, [], _gait),
}
NAMED = [(name, override, message) for name, (table, _, _) in BUILDERS.items()
         for override, message in table]


@pytest.mark.parametrize(("builder", "override", "message"), NAMED,
                         ids=[f"{b}:{o}" for b, o, _ in NAMED])
def test_a_value_no_run_can_be_made_with_is_one_line_naming_it(builder, override, message):
    _, groups, build = BUILDERS[builder]
    with pytest.raises(ConfigError) as err:
        build(compose_config(["terrain=flat", *groups, override]))
    assert str(err.value).startswith(message), str(err.value)
    assert "\n" not in str(err.value)


PLAN_BAD = [  # (the plan's arguments, the line it must print): each kind of config group
    (["terrain=flat", "controller.rate=300"], "error: controller.rate 300: expected"),
    (["terrain=flat", "planner=nominal", "scoring.foot_drop_tolerance=-0.1"],
     "error: scoring.foot_drop_tolerance -0.1: expected"),
    (["terrain=flat", "planner=nominal", "planner.horizon=0"],
     "error: planner.horizon 0: expected a whole number of phases"),
    (["controller.kp_joint=-1"], "error: controller.kp_joint -1: expected a number >= 0"),
    (["controller.kp_pos=[2000,2000]"], "error: controller.kp_pos [2000, 2000]: expected a list "
                                        "of 3 numbers >= 0"),
    (["++controller.kp_joitn=100"], "error: controller.kp_joitn: unknown key; known: name,"),
    (["controller.kd_swing=nan"], "error: controller.kd_swing: expected a finite number, got nan"),
    (["planner.horizon=0"], "error: planner.horizon 0: expected a whole number of phases >= 1"),
    (["planner.bounds.swing_T=[0.9,0.35]"], "error: planner.bounds.swing_T [0.9, 0.35]: expected "
                                            "[min, max]"),
    (["planner.foothold_rule=paperr"], "error: planner.foothold_rule 'paperr': expected one of"),
    (["planner.weights.terrain=nan"], "error: planner.weights.terrain: expected a finite number"),
    (["planner.cma.sigma0=0"], "error: planner.cma.sigma0 0: expected a positive number"),
    (["++planner.horizn=6"], "error: planner.horizn: unknown key; known: name, horizon,"),
]


@pytest.mark.slow  # a plan in a subprocess each, ~2 s
@pytest.mark.parametrize(("args", "line"), PLAN_BAD, ids=[" ".join(a) for a, _ in PLAN_BAD])
def test_plan_with_a_value_no_trial_can_run_with_is_one_line_exit_2(tmp_path, args, line):
    r = subprocess.run([sys.executable, "-m", "locoplan.cli", "plan", *args, "--out", "o"],
                       cwd=tmp_path, capture_output=True, text=True, timeout=300, check=False)
    assert r.returncode == 2, r.stderr
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith(line), lines
    assert list(tmp_path.iterdir()) == []  # nothing written, no hidden staging folder


@pytest.mark.slow
@pytest.mark.parametrize(("overrides", "named"), [
    (["planner=nominal", "scoring.torque_tolerance_s=-1"], r"^scoring\.torque_tolerance_s -1"),
    # the grid's second point: every point's parameters are built before any runs
    (["planner=nominal", "controller.kp_joint=100,-1"], r"^controller\.kp_joint -1"),
    (["planner.cma.sigma0=1.0,0"], r"^planner\.cma\.sigma0 0: expected a positive"),
])
def test_a_sweep_with_a_value_no_trial_can_run_with_stops_before_writing(tmp_path, overrides,
                                                                         named):
    from locoplan.experiment.sweep import run_sweep

    with pytest.raises(ConfigError, match=named):
        run_sweep(["terrain=flat", *overrides], "s", 1, out_dir=tmp_path / "s",
                  progress=io.StringIO())
    assert not (tmp_path / "s").exists()
