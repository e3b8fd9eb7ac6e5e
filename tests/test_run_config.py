"""sim.* and controller.* values that pass the type check but no trial can run with: each is a
one-line error naming the key before anything is built (issue 11)."""

from __future__ import annotations

import subprocess
import sys

import pytest

from locoplan.checks import check_run_config
from locoplan.config import compose_config
from locoplan.errors import ConfigError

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
