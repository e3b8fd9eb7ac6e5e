"""plan_violations: the soft-constraint cost of the plans a planner chose, as it priced them."""

import math

import pytest

from locoplan.config import compose_config
from locoplan.planning.plan import PhasePlan
from locoplan.planning.rollout import (
    CONSTRAINT_TERMS,
    INFEASIBLE_COST,
    plan_violations,
    planner_weights,
    rollout_plans,
)
from locoplan.planning.rollout import build as build_scenario


def _plan(**terms):
    return PhasePlan(phases=(), info={"terms": terms})


def test_only_the_soft_constraints_count_and_each_by_its_weight():
    w = {"reach": 10_000.0, "clearance": 10_000.0, "velocity": 300.0, "capture": 1_000.0}
    plans = [
        _plan(reach=0.004, velocity=50.0),        # 40: a slow plan is no violation
        _plan(reach=0.005, clearance=0.007),      # 120: over
        _plan(capture=0.2),                       # 200: over
        _plan(stability=1.0),                     # weight absent: 0
    ]
    out = plan_violations(plans, w)
    assert out["plan_violation_max"] == pytest.approx(200.0)
    assert out["infeasible_replans"] == 2
    assert INFEASIBLE_COST == 100.0
    # the objective's own trade-offs are not constraints
    assert not {"velocity", "energy", "terrain", "step_length", "step_duration",
                "box"} & set(CONSTRAINT_TERMS)


def test_a_planner_without_terms_or_replans_gives_nan():
    for plans, w in (([PhasePlan(phases=())], {"reach": 1.0}), ([], {"reach": 1.0}),
                     ([_plan(reach=1.0)], None)):
        out = plan_violations(plans, w)
        assert math.isnan(out["plan_violation_max"]) and math.isnan(out["infeasible_replans"])


@pytest.mark.slow  # two plan-only rollouts, ~10 s
def test_flat_ground_plans_are_feasible_and_a_20cm_hurdle_is_not():
    # flat ground: every chosen plan inside its constraints
    cfg = compose_config(["terrain=flat"])
    plans, _ = rollout_plans(cfg, max_phases=12)
    weights = planner_weights(build_scenario(cfg)[3])
    flat = plan_violations(plans, weights)
    assert flat["infeasible_replans"] == 0 and flat["plan_violation_max"] < INFEASIBLE_COST
    # a 20 cm bar: from the first cycle before it on, the planner finds no plan within the
    # legs' reach and clearance (README 'Results', the hurdle's geometry); the record says so
    cfg = compose_config(["terrain=hurdle", "terrain.height=0.20"])
    plans, _ = rollout_plans(cfg, max_phases=12)
    bar = plan_violations(plans, planner_weights(build_scenario(cfg)[3]))
    assert bar["infeasible_replans"] >= 3 and bar["plan_violation_max"] > 10 * INFEASIBLE_COST
