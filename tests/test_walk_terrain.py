"""Closed loop on rough terrain with the default (coupled) planner: MuJoCo decides."""

import numpy as np
import pytest

from locoplan.config import compose_config
from locoplan.experiment.trial import run_trial


@pytest.mark.parametrize("overrides", [
    [],                                   # the default scenario: coupled on paper_stones
    ["terrain=gap"],                      # a 25 cm gap
    ["terrain=stairs", "terrain.direction=up_down"],
    ["terrain=gap", "terrain.far_side=-0.12"],   # seed 1 lost a front foot over the near rim
])                                               # before feet kept their radius from edges
def test_coupled_planner_crosses(overrides):
    cfg = compose_config([*overrides, "seed=1"])
    res = run_trial(cfg)
    assert res["reason"] == "reached_goal", {k: v for k, v in res.items() if k[0] != "_"}
    assert res["mean_velocity_mps"] >= 0.10
    # the feet land where they were planned (an independent check of the executor)
    assert res["foothold_error_max_m"] < 0.05
    # and no foothold of the executed plan lies in a hole
    hm_cfg = compose_config([*overrides, "seed=1"])
    from locoplan.experiment.trial import Scenario

    hm = Scenario(hm_cfg).heightmap
    fh = np.array([p.current.foothold for p in res["_plans"] if p.current.foothold is not None])
    assert not hm.is_hole(fh[:, 0], fh[:, 1]).any()
    # nor so near an edge that the foot sphere overhangs it (measured on the height map)
    from locoplan.planning.rollout import edge_clearance

    assert edge_clearance(hm, fh[:, 0], fh[:, 1]).min() >= float(cfg.robot.foot_radius)
