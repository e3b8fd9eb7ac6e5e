"""Closed loop on rough terrain with the default (coupled) planner: MuJoCo decides.

The robot gets across, with the torque and joint limits and resting shanks recorded rather than
ending the trial (``scoring.* = null``). Under the paper's strict scoring (the default) these
crossings are not yet successes: a knee presses its stop (joint_limit), a torque demand stays
over the limit, or on the stairs a shank rests on a step edge for more than 0.2 s (fell);
the committed results/ablation tables count them, and the README says why.
"""

import numpy as np
import pytest

from locoplan.config import compose_config
from locoplan.experiment.trial import run_trial

RECORD_LIMITS = ["scoring.torque_tolerance_s=null", "scoring.joint_range_tolerance=null",
                 "scoring.joint_speed_limit=null", "scoring.shank_contact_tolerance_s=null"]

pytestmark = pytest.mark.slow  # closed-loop trials over terrain, ~6 s each


@pytest.mark.parametrize("overrides", [
    [],                                   # the default scenario: coupled on paper_stones
    ["terrain=gap"],                      # a 25 cm gap
    # stairs up and down, the limits recorded, not scored (strict scoring: 6/20 up, README
    # 'Results'); before the leg-terrain terms the trunk rolled over on the way down
    ["terrain=stairs", "terrain.direction=up_down"],
    ["terrain=gap", "terrain.far_side=-0.12"],   # seed 1 lost a front foot over the near rim
])                                               # before feet kept their radius from edges
def test_coupled_planner_crosses(overrides):
    cfg = compose_config([*overrides, "seed=1", *RECORD_LIMITS])
    res = run_trial(cfg)
    assert res["reason"] == "reached_goal", {k: v for k, v in res.items() if k[0] != "_"}
    assert res["mean_velocity_mps"] >= 0.10
    # the limits were watched and recorded, not ignored
    for key in ("max_joint_range_excess_rad", "max_joint_speed_radps", "max_torque_overrun_s"):
        assert np.isfinite(res[key]) and res[key] >= 0.0, key
    # the feet land where they were planned (an independent check of the executor)
    assert res["foothold_error_max_m"] < 0.05
    # and no foothold of the executed plan lies in a hole
    hm_cfg = compose_config([*overrides, "seed=1", *RECORD_LIMITS])
    from locoplan.experiment.trial import Scenario

    hm = Scenario(hm_cfg).heightmap
    fh = np.array([p.current.foothold for p in res["_plans"] if p.current.foothold is not None])
    assert not hm.is_hole(fh[:, 0], fh[:, 1]).any()
    # nor so near an edge that the foot sphere overhangs it (measured on the height map)
    from locoplan.planning.rollout import edge_clearance

    assert edge_clearance(hm, fh[:, 0], fh[:, 1]).min() >= float(cfg.robot.foot_radius)
