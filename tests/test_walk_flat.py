"""Closed loop, for real: MuJoCo, the force QP, the nominal planner, on flat ground."""

import pytest

from locoplan.config import compose_config
from locoplan.experiment.trial import run_trial


@pytest.mark.parametrize("seed", range(10))
def test_crawls_to_the_goal_on_flat_ground(seed):
    cfg = compose_config(["terrain=flat", "planner=nominal", f"seed={seed}",
                          "gait.velocity=0.15"])
    res = run_trial(cfg)
    assert res["reason"] == "reached_goal", res
    assert res["mean_velocity_mps"] >= 0.12
    assert res["distance_m"] >= 2.9
