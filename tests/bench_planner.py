"""Benchmark: one replan of the coupled and decoupled planners mid-way over the default
stepping stones (targets: median at most 50 ms on one core, goal under 20 ms).

Run with ``OPENBLAS_NUM_THREADS=1 pytest tests/bench_planner.py --benchmark-enable``. No
timing is asserted. ``locoplan bench`` (locoplan/bench.py) gives the full table.
"""

from dataclasses import replace

import pytest

from locoplan.config import compose_config
from locoplan.planning.rollout import build, start_state


@pytest.mark.parametrize("planner", ["coupled", "decoupled"])
def test_replan_stepping_stones(benchmark, planner):
    cfg = compose_config(["terrain=stepping_stones", f"planner={planner}", "seed=0"])
    robot, hm, _cm, pl, gait, _rng = build(cfg)
    st = start_state(robot, hm, gait, pl.stability_margin)
    for _ in range(8):  # walk onto the stones
        st = replace(pl.plan(st).next_state(), lateral_ref=float(hm.start[1]))
    plan = benchmark(pl.plan, st)
    assert len(plan.phases) == int(cfg.planner.horizon)
