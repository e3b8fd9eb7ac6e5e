"""sim.*, controller.*, scoring.* and the nominal planner's values that pass the type check but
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
from locoplan.config import compose_config
from locoplan.errors import ConfigError
from locoplan.experiment.outcome import ScoringParams
from locoplan.planning.nominal import NominalParams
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


@pytest.mark.parametrize(("override", "message"), BAD, ids=[b[0] for b in BAD])
def test_a_value_no_trial_can_run_with_is_named(override, message):
    with pytest.raises(ConfigError) as err:
        check_run_config(compose_config(["terrain=flat", override]))
    assert str(err.value).startswith(message) or f"{err.value.what}: {err.value.message}" \
        .startswith(message), str(err.value)


@pytest.mark.slow
def test_the_shipped_config_and_whole_step_rates_pass():
    check_run_config(compose_config([]))
    for rate in (1000, 500, 250, 200, 125, 100):
        check_run_config(compose_config(["terrain=flat", f"controller.rate={rate}"]))


@pytest.mark.slow
def test_plan_with_a_bad_rate_is_one_line_exit_2_and_writes_nothing(tmp_path):
    r = subprocess.run([sys.executable, "-m", "locoplan.cli", "plan", "terrain=flat",
                        "controller.rate=300", "--out", "o"], cwd=tmp_path,
                       capture_output=True, text=True, timeout=300, check=False)
    assert r.returncode == 2
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: controller.rate 300: expected")
    assert not (tmp_path / "o").exists()


SCORING_BAD = [
    ("scoring.torque_tolerance_s=-1", "scoring.torque_tolerance_s -1: expected a number >= 0 [s] "
                                      "or null"),
    ("scoring.knee_radius=-0.06", "scoring.knee_radius -0.06: expected a number >= 0 [m] or null"),
    ("scoring.joint_speed_limit=nan", "scoring.joint_speed_limit nan: expected a number >= 0"),
    ("++scoring.torque_tolerence_s=0.1", "scoring.torque_tolerence_s: unknown key; known: "
                                         "torque_tolerance_s, joint_range_tolerance"),
]


@pytest.mark.parametrize(("override", "message"), SCORING_BAD, ids=[b[0] for b in SCORING_BAD])
def test_a_scoring_value_that_is_no_limit_is_named(override, message):
    with pytest.raises(ConfigError) as err:
        ScoringParams.from_config(compose_config(["terrain=flat", override]))
    assert str(err.value).startswith(message), str(err.value)
    assert "\n" not in str(err.value)


def test_scoring_null_is_a_limit_that_never_ends_a_trial_and_a_margin_of_0():
    cfg = compose_config(["terrain=flat", "scoring.torque_tolerance_s=null",
                          "scoring.knee_radius=null", "scoring.foot_drop_tolerance=0"])
    s = ScoringParams.from_config(cfg)
    assert (s.torque_tolerance_s, s.knee_radius, s.foot_drop_tolerance) == (math.inf, 0.0, 0.0)
    assert s.joint_range_tolerance == cfg.scoring.joint_range_tolerance == 0.01
    assert ScoringParams.from_config(OmegaConf.create({"sim": {}})) == ScoringParams()


def test_the_simulators_parameters_are_the_configs_values():
    cfg = compose_config(["terrain=flat", "sim.dt=0.002", "sim.terrain_geoms=false"])
    p = check_run_config(cfg)
    assert p == SimParams.from_config(cfg)
    assert (p.dt, p.max_time, p.settle_time, p.friction, p.terrain_geoms) == (
        0.002, cfg.sim.max_time, cfg.sim.settle_time, cfg.sim.friction, False)
    assert (p.init_pos_noise, p.init_rot_noise, p.fall_height, p.fall_angle) == tuple(
        cfg.sim[k] for k in ("init_pos_noise", "init_rot_noise", "fall_height", "fall_angle"))


NOMINAL_BAD = [
    ("planner.horizon=0", "planner.horizon 0: expected a whole number of phases >= 1"),
    ("planner.stability_margin=-0.1", "planner.stability_margin -0.1: expected a number >= 0 [m]"),
    ("planner.cop_weight=inf", "planner.cop_weight inf: expected a number >= 0"),
]


@pytest.mark.parametrize(("override", "message"), NOMINAL_BAD, ids=[b[0] for b in NOMINAL_BAD])
def test_a_nominal_planner_value_no_plan_can_be_made_with_is_named(override, message):
    cfg = compose_config(["terrain=flat", "planner=nominal", override])
    with pytest.raises(ConfigError) as err:
        NominalParams.from_config(cfg.planner)
    assert str(err.value).startswith(message), str(err.value)


def test_the_nominal_planners_parameters_are_the_configs_values():
    cfg = compose_config(["terrain=flat", "planner=nominal", "planner.horizon=4"])
    assert NominalParams.from_config(cfg.planner) == NominalParams(
        4, cfg.planner.stability_margin, cfg.planner.cop_weight)
    assert NominalParams.from_config(OmegaConf.create({"horizon": 6, "stability_margin": 0.1})
                                     ).cop_weight == 0.3


@pytest.mark.slow  # two plans in subprocesses, ~6 s
@pytest.mark.parametrize(("override", "line"), [
    ("scoring.foot_drop_tolerance=-0.1", "error: scoring.foot_drop_tolerance -0.1: expected"),
    ("planner.horizon=0", "error: planner.horizon 0: expected a whole number of phases"),
])
def test_plan_with_a_bad_scoring_or_planner_value_is_one_line_exit_2(tmp_path, override, line):
    r = subprocess.run([sys.executable, "-m", "locoplan.cli", "plan", "terrain=flat",
                        "planner=nominal", override, "--out", "o"], cwd=tmp_path,
                       capture_output=True, text=True, timeout=300, check=False)
    assert r.returncode == 2, r.stderr
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith(line), lines
    assert list(tmp_path.iterdir()) == []  # nothing written, no hidden staging folder


@pytest.mark.slow
def test_a_sweep_with_a_bad_scoring_value_stops_before_writing(tmp_path):
    from locoplan.experiment.sweep import run_sweep

    with pytest.raises(ConfigError, match=r"scoring\.torque_tolerance_s -1"):
        run_sweep(["terrain=flat", "planner=nominal", "scoring.torque_tolerance_s=-1"], "s", 1,
                  out_dir=tmp_path / "s", progress=io.StringIO())
    assert not (tmp_path / "s").exists()
