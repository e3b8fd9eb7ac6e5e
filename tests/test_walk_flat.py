"""Closed loop, for real: MuJoCo, the force QP, the coupled planner (CMA-ES), on flat ground,
scored strictly (torque and joint limits end a trial)."""

import pytest

from locoplan.config import compose_config
from locoplan.experiment.trial import run_trial

pytestmark = pytest.mark.slow  # ten closed-loop trials, ~8 s each


@pytest.mark.parametrize("seed", range(10))
def test_crawls_to_the_goal_on_flat_ground(seed):
    cfg = compose_config(["terrain=flat", "planner=coupled", f"seed={seed}",
                          "gait.velocity=0.15"])
    res = run_trial(cfg)
    assert res["reason"] == "reached_goal", res
    assert abs(res["mean_velocity_mps"] - 0.15) <= 0.015  # the command, within 10 %
    assert res["distance_m"] >= 2.9
