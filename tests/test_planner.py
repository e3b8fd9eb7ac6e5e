"""The coupled and decoupled planners on known terrains (the real flat and stepping-stone
generators): optimization pays, the command is tracked, every in-bounds candidate is finite,
the same seed gives the same plan, footholds avoid the gaps."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from locoplan.checks import check_run_config
from locoplan.config import compose_config
from locoplan.errors import ConfigError
from locoplan.planning.factory import PLANNERS, make_planner
from locoplan.planning.protocol import OptimizingPlanner, Planner
from locoplan.planning.rollout import build, edge_clearance, rollout_plans, start_state
from locoplan.terrain import HeightMap


def setup(terrain: str, planner: str = "coupled", seed: int = 0, *over: str):
    cfg = compose_config([f"terrain={terrain}", f"planner={planner}", f"seed={seed}", *over])
    robot, hm, cm, pl, gait, _rng = build(cfg)
    return cfg, robot, hm, cm, pl, gait


def walking_state(pl, hm, robot, gait, phases: int = 4):
    """A mid-walk state: a few replans from the start, the state following the plan."""
    st = start_state(robot, hm, gait, pl.stability_margin)
    for _ in range(phases):
        st = replace(pl.plan(st).next_state(), lateral_ref=float(hm.start[1]))
    return st


def nominal_vector(pb):
    """Nominal durations, no foothold shift, the reference CoP law (the planner's initial
    guess with its foothold search undone)."""
    u = pb.u0.copy()
    lay = pb.layout
    sw = lay.df_idx[:, 0] >= 0
    u[lay.df_idx[sw]] = 0.0
    u[lay.t_idx] = lay.nominal[lay.t_idx]
    return u


@pytest.mark.slow
def test_optimized_plan_beats_the_nominal_plan_on_stepping_stones():
    _cfg, robot, hm, _cm, pl, gait = setup("stepping_stones")
    st = walking_state(pl, hm, robot, gait, phases=3)
    better = 0
    for _ in range(4):
        pb = pl.problem(st)
        f_nom = float(pl.evaluate(nominal_vector(pb)[None], pb)[0][0])
        plan = pl.plan(st)
        assert plan.cost <= f_nom
        better += plan.cost < f_nom
        st = replace(plan.next_state(), lateral_ref=float(hm.start[1]))
    assert better == 4


@pytest.mark.slow
@pytest.mark.parametrize("planner,velocity", [
    ("coupled", 0.15),
    ("coupled", 0.30),
    ("decoupled", 0.15), ("decoupled", 0.30)])
def test_planned_velocity_matches_the_command_on_flat_ground(planner, velocity):
    """No stride constant: the footholds follow the plan's own speed (issue 10)."""
    cfg = compose_config(["terrain=flat", f"planner={planner}", "seed=0",
                          "planner.weights.terrain=0.0", "terrain.goal_x=2.5",
                          f"gait.velocity={velocity}"])
    plans, _ = rollout_plans(cfg)
    cyc = len(cfg.gait.sequence)
    steady = [p.current for p in plans[cyc:]]  # after the first cycle from rest
    x0, t0 = steady[0].com0[0], steady[0].t_start
    x1, t1 = steady[-1].end()[0][0], steady[-1].t_end
    v = (x1 - x0) / (t1 - t0)
    assert v == pytest.approx(float(cfg.gait.velocity), rel=0.10)


def test_the_guess_takes_the_cadence_the_objective_scores_lowest():
    """planner.cadence: one initial guess per scale of the nominal durations (its own foothold
    search and CoP), the lowest-scoring one kept, its durations and step terms scaled."""
    from locoplan.planning import kernel

    _cfg, robot, hm, _cm, pl, gait = setup("stepping_stones", "coupled", 0, "gait.velocity=0.3")
    st = start_state(robot, hm, gait, pl.stability_margin)
    scales = pl.params.cadence
    assert len(scales) > 1
    costs_by_scale = {}
    for c in scales:
        pb = pl.refine_footholds(pl._problem(st, None, None, None, c))
        assert pb.layout.cadence == c
        T = pb.layout.nominal[pb.layout.t_idx]
        ref = np.clip([gait.nominal_duration(k) * c for k in pb.layout.phase_index],
                      pb.layout.lo[pb.layout.t_idx], pb.layout.hi[pb.layout.t_idx])
        np.testing.assert_allclose(T, ref)
        costs_by_scale[c] = float(kernel.objective(pb.u0[None, :], np.zeros(1),
                                                   pl.kernel_problem(pb))[0][0])
    chosen = pl.problem(st)
    assert chosen.layout.cadence == min(costs_by_scale, key=costs_by_scale.get)
    assert len(set(costs_by_scale.values())) == len(scales)  # the scales do differ


@pytest.mark.slow
def test_a_faster_command_makes_the_objective_choose_a_faster_cadence():
    """On flat ground the objective keeps the gait's timing at 0.10 m/s and the fastest scale
    at 0.40 m/s (a long stride at the nominal cadence takes the legs past their reach)."""
    chosen = {}
    for v in (0.10, 0.40):
        cfg = compose_config(["terrain=flat", "planner=coupled", "seed=0",
                              "planner.weights.terrain=0.0", "terrain.goal_x=2.0",
                              f"gait.velocity={v}"])
        plans, _ = rollout_plans(cfg)
        chosen[v] = float(np.median([p.info["cadence"] for p in plans]))
        scales = tuple(cfg.planner.cadence)
    assert chosen[0.10] == max(scales)
    assert chosen[0.40] == min(scales)


def test_a_decoupled_planner_takes_one_cadence():
    cfg = compose_config(["terrain=flat", "planner=decoupled", "planner.cadence=[1.0,0.8]"])
    with pytest.raises(ConfigError, match=r"planner.cadence \[1.0, 0.8\]: expected one scale"):
        build(cfg)


@pytest.mark.slow
@pytest.mark.parametrize("planner", ["coupled", "decoupled"])
def test_every_in_bounds_candidate_has_a_finite_cost(planner):
    _cfg, robot, hm, _cm, pl, gait = setup("stepping_stones", planner)
    rng = np.random.default_rng(5)
    for st in (start_state(robot, hm, gait, pl.stability_margin),
               walking_state(pl, hm, robot, gait, 2)):
        pb = pl.problem(st)
        z = rng.uniform(0.0, 10.0, (400, pb.layout.n_free))
        z[:8] = np.repeat([[0.0], [10.0]], 4, axis=0)  # box corners
        u, excess = pb.layout.unscale(z, pb.u0)
        assert np.all(excess == 0)
        total, terms = pl.evaluate(u, pb, excess)
        assert np.all(np.isfinite(total))
        for name, val in terms.items():
            assert np.all(np.isfinite(val)), name


@pytest.mark.slow
@pytest.mark.parametrize("planner", ["coupled", "decoupled"])
def test_same_seed_gives_the_same_plan(planner):
    def plans(seed):
        _cfg, robot, hm, _cm, pl, gait = setup("stepping_stones", planner, seed)
        st = start_state(robot, hm, gait, pl.stability_margin)
        out = []
        for _ in range(3):
            p = pl.plan(st)
            out.append(p)
            st = p.next_state()
        return out

    a, b, c = plans(3), plans(3), plans(4)
    for pa, pb in zip(a, b, strict=True):
        assert pa.cost == pb.cost
        for qa, qb in zip(pa.phases, pb.phases, strict=True):
            assert qa.duration == qb.duration
            np.testing.assert_array_equal(qa.cop_shift, qb.cop_shift)
            if qa.foothold is not None:
                np.testing.assert_array_equal(qa.foothold, qb.foothold)
    assert any(pa.cost != pc.cost for pa, pc in zip(a, c, strict=False))


@pytest.mark.slow
def test_coupled_footholds_stay_on_stones_for_one_seed():
    """The Done-when check (all of seeds 0..19 in the benchmark), here for one seed."""
    cfg = compose_config(["terrain=stepping_stones", "planner=coupled", "seed=7"])
    plans, cm = rollout_plans(cfg)
    hm = cm.heightmap
    fh = np.array([p.current.foothold for p in plans if p.current.foothold is not None])
    assert plans[-1].current.end()[0][0] >= hm.goal_x
    assert not hm.is_hole(fh[:, 0], fh[:, 1]).any()
    assert edge_clearance(hm, fh[:, 0], fh[:, 1]).min() >= 0.02


def test_edge_clearance_on_a_known_stone():
    """The check itself, on a hand-made map: one 22 cm stone (nodes x 1.00..1.22, y 0.20..0.42)
    16 cm above a pit, 2 cm grid. Its edge lies between the last stone node and the first pit
    node, so the clearance of a point is known to within a cell."""
    xs, ys = np.arange(0.0, 2.0001, 0.02), np.arange(-0.4, 0.8001, 0.02)
    z = np.zeros((len(ys), len(xs)))
    inside = ((xs[None, :] > 0.99) & (xs[None, :] < 1.23)
              & (ys[:, None] > 0.19) & (ys[:, None] < 0.43))
    z[inside] = 0.16
    hm = HeightMap(z=z, resolution=0.02, origin=(0.0, -0.4), hole_below=0.05)
    c = edge_clearance(hm, np.array([1.11, 1.02, 1.11, 1.5]), np.array([0.31, 0.31, 0.22, 0.3]),
                       radius=0.2)
    assert c[0] == pytest.approx(0.12, abs=0.011)  # centre: 0.13 to the pit nodes - 0.01
    assert c[1] == pytest.approx(0.03, abs=0.011)
    assert c[2] == pytest.approx(0.03, abs=0.011)
    assert c[3] == 0.0  # over the pit


def test_factory_builds_both_planners():
    _cfg, robot, hm, cm, pl, _gait = setup("flat", "decoupled")
    assert type(pl).__name__ == "DecoupledPlanner"
    c2 = compose_config(["terrain=flat", "planner=coupled"])
    pl2 = make_planner(c2, robot, hm, cm, np.random.default_rng(0), check_run_config(c2)[1])
    assert type(pl2).__name__ == "CoupledPlanner"


@pytest.mark.slow
@pytest.mark.parametrize("name", sorted(PLANNERS))
def test_every_registered_planner_satisfies_the_protocol(name):
    """Each planner.name of the registry builds a Planner (plan, set_map); the CMA-ES ones
    also what the bench and the kernel warm-up call (OptimizingPlanner)."""
    _cfg, robot, hm, cm, _pl, _gait = setup("flat")
    cfg = compose_config(["terrain=flat", f"planner={name}"])
    pl = make_planner(cfg, robot, hm, cm, np.random.default_rng(0), check_run_config(cfg)[1])
    assert isinstance(pl, Planner)
    assert isinstance(pl, OptimizingPlanner) == (name != "nominal")


@pytest.mark.slow
def test_unknown_planner_name_lists_the_registered_ones():
    _cfg, robot, hm, cm, _pl, _gait = setup("flat")
    cfg = compose_config(["terrain=flat", "planner.name=cupled"])
    with pytest.raises(ConfigError) as err:
        make_planner(cfg, robot, hm, cm, np.random.default_rng(0), check_run_config(cfg)[1])
    msg = str(err.value)
    assert "\n" not in msg and "planner.name 'cupled'" in msg
    for name in ("nominal", "coupled", "decoupled", "decoupled_v1"):
        assert name in msg


@pytest.mark.slow
def test_first_plan_frees_the_start_cop_only_when_asked():
    """The first-plan branch is explicit: problem(first=...) overrides the planner's record."""
    _cfg, robot, hm, _cm, pl, gait = setup("flat")
    st = start_state(robot, hm, gait, pl.stability_margin)
    assert not pl.planned and pl.problem(st).layout.cop0_idx is not None
    assert pl.problem(st, first=False).layout.cop0_idx is None
    pl.plan(st)
    assert pl.planned and pl.problem(st).layout.cop0_idx is None
    assert pl.problem(st, first=True).layout.cop0_idx is not None


@pytest.mark.slow
@pytest.mark.parametrize("planner", ["nominal", "coupled", "decoupled"])
def test_plan_only_rollout_walks_from_the_trials_start_state(planner):
    """The kinematic rollout starts where the trial's first plan does (CoM shifted into the
    first support, at rest); every planner's plan, followed exactly, reaches the goal on the
    path (the nominal planner's once ran away exponentially from a centred start)."""
    cfg = compose_config(["terrain=flat", f"planner={planner}", "seed=0", "terrain.goal_x=1.5"])
    plans, _ = rollout_plans(cfg)
    ends = np.array([p.current.end()[0] for p in plans])
    assert ends[-1, 0] >= 1.5
    assert np.all(np.abs(ends[:, 1]) < 0.25), "the CoM sways about the path (crawl: ~0.13 m)"


def test_a_swing_whose_region_is_all_gap_is_searched_in_the_hole_region():
    """planner.hole_region: a rule point in the middle of a 40 cm gap has no solid cell in the
    34 x 28 cm region (the search's best is a hole); searched again in the 54 x 28 cm hole
    region, its foothold lands on solid ground past an edge, and only that swing's CMA-ES box
    widens. A rule point on solid ground keeps its search and its box."""
    _cfg, robot, hm, _cm, pl, gait = setup("gap", "coupled", 0, "terrain.gap_width=0.40",
                                           "planner.hole_region=[0.54,0.28]")
    st = start_state(robot, hm, gait, pl.stability_margin)
    pb = pl._problem(st, None, None, None, 1.0)
    lay = pb.layout
    sw = np.flatnonzero(lay.df_idx[:, 0] >= 0)[:2]
    x_mid = float(_cfg.terrain.gap_x) + 0.20  # the gap's middle
    rule = np.array([[x_mid, 0.3], [0.3, 0.3]])  # in the gap; on the start platform
    assert hm.is_hole(rule[:1, 0], rule[:1, 1]).all() and not hm.is_hole(rule[1:, 0],
                                                                         rule[1:, 1]).any()
    from locoplan.planning import costs
    p = pl.params
    off = costs.best_offsets(pl.cm, hm, rule, p.bounds.foothold, p.foothold_search_step,
                             p.terrain_threshold, p.terrain_gain)
    cells = rule + off
    assert hm.is_hole(cells[:1, 0], cells[:1, 1]).all()  # no solid cell within 17 cm
    off2, lay2 = pl._search_past_holes(lay, sw, rule, off, None)
    landed = rule + off2
    assert not hm.is_hole(landed[:, 0], landed[:, 1]).any()
    assert abs(off2[0, 0]) > p.bounds.foothold[0] / 2  # beyond the paper's region
    assert abs(off2[0, 0]) <= p.hole_region[0] / 2 + 1e-9
    np.testing.assert_array_equal(off2[1], off[1])  # the solid one keeps its cell
    np.testing.assert_allclose(lay2.hi[lay.df_idx[sw[0]]], np.asarray(p.hole_region) / 2)
    np.testing.assert_array_equal(lay2.hi[lay.df_idx[sw[1]]], lay.hi[lay.df_idx[sw[1]]])
    mask = np.ones(lay.n, bool)
    mask[lay.df_idx[sw[0]]] = False
    np.testing.assert_array_equal(lay2.lo[mask], lay.lo[mask])


@pytest.mark.slow
def test_the_hole_region_changes_no_plan_on_a_terrain_without_holes():
    """On stairs (no hole anywhere) the plans with planner.hole_region (the default) and without
    it are the same bits: it acts only where the paper's region holds no solid cell."""
    cfg = compose_config(["terrain=stairs", "planner=coupled", "seed=0"])
    runs = []
    for hole_region in (cfg.planner.hole_region, None):
        robot, hm, _cm, pl, gait, _rng = build(cfg)
        pl.params = replace(pl.params, hole_region=None if hole_region is None
                            else tuple(hole_region))
        st = start_state(robot, hm, gait, pl.stability_margin)
        got = []
        for _ in range(14):  # two cycles and more: the first riser's footholds
            plan = pl.plan(st)
            got.append((plan.current.com0.tolist(), plan.current.t_end,
                        [np.asarray(ph.foothold).tolist() for ph in plan.phases
                         if ph.foothold is not None]))
            st = replace(plan.next_state(), lateral_ref=float(hm.start[1]))
        runs.append(got)
    assert max(fh[0] for fh in runs[0][-1][2]) > 0.8  # footholds on the first step (x 0.8)
    assert runs[0] == runs[1]
