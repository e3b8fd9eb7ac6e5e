"""The compiled objective (planning/kernel.py) against the numpy reference (HorizonModel.simulate
plus CoupledPlanner.terms): the same terms, to rounding, for random populations of every planner
variant, on terrains with holes, slopes and steps."""

from __future__ import annotations

import numpy as np
import pytest

from locoplan.config import compose_config
from locoplan.planning import kernel
from locoplan.planning.rollout import build, start_state

VARIANTS = [
    ["planner=coupled"],
    ["planner=coupled", "planner.foothold_frame=com"],
    ["planner=coupled", "planner.foothold_rule=command"],
    ["planner=coupled", "planner.foothold_rule=neutral"],
    ["planner=coupled", "planner.foothold_rule=paper", "planner.lateral_from_path=false"],
    ["planner=coupled", "planner.cop_variables=shift"],
    ["planner=decoupled"],
    ["planner=decoupled_v1"],
]
TERRAINS = ["paper_stones", "stairs", "gap"]


def _problems(overrides):
    cfg = compose_config(overrides)
    robot, hm, _cm, planner, gait, _ = build(cfg)
    state = start_state(robot, hm, gait, float(cfg.planner.stability_margin))
    pbs = [planner.problem(state)]  # the first plan: the initial CoP is a variable
    for _ in range(7):  # and some states of a plan-only walk (the CoP continuous)
        state = planner.plan(state).next_state()
    pbs.append(planner.problem(state))
    return planner, pbs


def _populations(pbs, seed):
    """(problem, u, box excess) of 32 random candidates per problem: 16 near the guess and 16
    far from it (outside the boxes too: the box term)."""
    rng = np.random.default_rng(seed)
    for pb in pbs:
        z0 = pb.layout.scale(pb.u0)
        Z = np.vstack([z0 + rng.normal(0, 0.3, (16, len(z0))),
                       z0 + rng.normal(0, 3.0, (16, len(z0)))])
        yield (pb, *pb.layout.unscale(Z, pb.u0))


def test_the_warm_call_loads_the_foothold_checks_a_replan_uses():
    """experiment/warm.py also calls kernel.foothold_checks on the warm problem's arrays (and
    terrain/heightmap.bilinear on a float64 and a float32 grid): a
    replan's initial guess then finds that very version (numba compiles one per argument type),
    so a forked trial compiles nothing of its own."""
    from locoplan.experiment import warm
    from locoplan.terrain import heightmap

    assert warm.warm()
    warmed = set(heightmap._bilinear_points.signatures)
    assert len(warmed) >= 2
    cfg = compose_config(["terrain=stairs"])
    robot, hm, _cm, planner, gait, _ = build(cfg)
    planner.problem(start_state(robot, hm, gait, float(cfg.planner.stability_margin)))
    assert len(kernel._foothold_checks.signatures) == 1
    # ...and the guess's map lookups (height and cost maps) compiled no version of their own
    assert set(heightmap._bilinear_points.signatures) == warmed


@pytest.mark.slow
@pytest.mark.parametrize("terrain", TERRAINS)
@pytest.mark.parametrize("variant", VARIANTS, ids=lambda v: "-".join(v))
def test_kernel_matches_numpy_reference(variant, terrain):
    planner, pbs = _problems([f"terrain={terrain}", *variant])
    for pb, u, excess in _populations(pbs, 7):
        total_k, terms_k = kernel.objective(u, excess, planner.kernel_problem(pb))
        total_n, terms_n = planner.evaluate(u, pb, excess)
        for i, name in enumerate(kernel.TERMS):
            np.testing.assert_allclose(terms_k[:, i], terms_n[name], rtol=1e-9, atol=1e-9,
                                       err_msg=name)
        np.testing.assert_allclose(total_k, total_n, rtol=1e-9, atol=1e-9)
        assert np.ptp(total_n) > 0  # the population really differs


@pytest.mark.slow
def test_kernel_terms_are_every_numpy_term():
    planner, (pb, _) = _problems(["terrain=flat"])
    _, terms = planner.evaluate(pb.u0[None], pb, np.zeros(1))
    assert set(terms) == set(kernel.TERMS)


@pytest.mark.slow
@pytest.mark.parametrize("variant", [["planner=coupled"], ["planner=decoupled"]],
                         ids=lambda v: "-".join(v))
def test_motion_only_rollout_is_the_full_rollouts_motion(variant):
    """simulate(costs=False), which plans are built from, moves exactly as the full rollout
    (bitwise), so the shortcut cannot change a plan."""
    planner, pbs = _problems(["terrain=gap", *variant])
    rng = np.random.default_rng(3)
    for pb in pbs:
        z0 = pb.layout.scale(pb.u0)
        u, _ = pb.layout.unscale(z0 + rng.normal(0, 1.0, (8, len(z0))), pb.u0)
        full, motion = planner.simulate(u, pb), planner.simulate(u, pb, costs=False)
        for name in ("T", "com0", "vel0", "cop0", "dp", "com_end", "vel_end", "height",
                     "travel", "footholds", "feet", "region"):
            np.testing.assert_array_equal(getattr(motion, name), getattr(full, name),
                                          err_msg=name)
        assert motion.reach is None and motion.cop_margin is None


@pytest.mark.parametrize("terrain", ["paper_stones", "flat", "gap"])
def test_the_warm_problem_has_the_argument_types_of_every_replan(terrain):
    """The sweep's fork server loads the compiled kernel with one call on kernel.warm_problem
    (experiment/warm.py): only if its arguments have the numba types of a real replan's, on
    every terrain (a flat map's grid is a broadcast view, a HeightMap's own read-only), is the
    version it loads the one the trials use (numba compiles one version per argument type)."""
    from dataclasses import fields

    from numba import typeof

    cfg = compose_config([f"terrain={terrain}"])
    robot, hm, _cm, planner, gait, _ = build(cfg)
    pb = planner.problem(start_state(robot, hm, gait, float(cfg.planner.stability_margin)))
    real, warm = planner.kernel_problem(pb), kernel.warm_problem()
    def types(kp):  # not dataclasses.astuple: it copies the arrays (a copy is writable)
        return [(f.name, typeof(getattr(kp, f.name))) for f in fields(kp)]

    assert types(real) == types(warm)


@pytest.mark.slow
def test_kernel_matches_numpy_on_a_noisy_map():
    """A perceived map with 2 cm of noise (HeightMap.noise_std set, as errors.map makes it): the
    swing's noise tolerance is in both the compiled objective and the numpy reference."""
    from locoplan.terrain.heightmap import HeightMap

    planner, pbs = _problems(["terrain=paper_stones"])
    hm = planner.hm
    noisy = HeightMap(hm.z + 0.02 * np.random.default_rng(5).standard_normal(hm.z.shape),
                      hm.resolution, hm.origin, hm.start, hm.goal_x, hm.hole_below,
                      "noisy", noise_std=0.02)
    planner.set_map(noisy, planner.cm)
    rng = np.random.default_rng(8)
    for pb in pbs:
        z0 = pb.layout.scale(pb.u0)
        u, excess = pb.layout.unscale(z0 + rng.normal(0, 0.5, (24, len(z0))), pb.u0)
        kp = planner.kernel_problem(pb)
        assert kp.params[kernel._P_SWTOL] > 0
        total_k, _ = kernel.objective(u, excess, kp)
        total_n, _ = planner.evaluate(u, pb, excess)
        np.testing.assert_allclose(total_k, total_n, rtol=1e-9, atol=1e-9)


def test_tile_max_bounds_every_bilinear_stencil_and_is_tight():
    """kernel.tile_max: each tile is the highest node of its span (tight), and every stencil the
    kernel's bilinear lookup reads (nodes ix, ix + 1 and iy, iy + 1) lies inside the tile the
    skip test reads, on maps whose sides are and are not whole tiles."""
    rng = np.random.default_rng(5)
    n = kernel.TILE
    for ny, nx in ((2, 2), (9, 9), (10, 13), (5, 17), (41, 23)):
        z = rng.normal(size=(ny, nx))
        tiles = kernel.tile_max(z)
        assert tiles.shape == (-(-(ny - 1) // n), -(-(nx - 1) // n))
        assert not tiles.flags.writeable
        for iy in range(ny - 1):
            for ix in range(nx - 1):
                assert tiles[iy // n, ix // n] >= z[iy:iy + 2, ix:ix + 2].max()
        for ty, tx in np.ndindex(tiles.shape):
            assert tiles[ty, tx] == z[ty * n:ty * n + n + 1, tx * n:tx * n + n + 1].max()


@pytest.mark.slow
@pytest.mark.parametrize("terrain", ["paper_stones", "stairs", "gap"])
def test_skipping_leg_points_above_their_tile_changes_no_bit(terrain):
    """The leg points that clear their tile's highest node skip their lookups: every term is
    bitwise what it is with no point skipped (tiles at +inf bound nothing), on random
    populations near and far from the guess, and some points are skipped (the skipped run is
    not the same computation by accident: a tile map at -inf would skip every point, and
    changes the clearance term)."""
    from dataclasses import replace

    planner, pbs = _problems([f"terrain={terrain}"])
    for pb, u, excess in _populations(pbs, 11):
        kp = planner.kernel_problem(pb)
        none_skipped = replace(kp, zleg_tiles=np.full_like(kp.zleg_tiles, np.inf))
        all_skipped = replace(kp, zleg_tiles=np.full_like(kp.zleg_tiles, -np.inf))
        _, terms = kernel.objective(u, excess, kp)
        _, reference = kernel.objective(u, excess, none_skipped)
        np.testing.assert_array_equal(terms, reference)
        clearance = [kernel.TERMS.index("clearance"), kernel.TERMS.index("next_swing")]
        _, skipped = kernel.objective(u, excess, all_skipped)
        assert (skipped[:, clearance] < reference[:, clearance]).any()


def test_hfe_excess_and_knee_without_trigonometry_match_the_angle():
    """kernel._hfe (the knee by the angle-sum identities, the angle only outside the range's
    sector) against horizon.hfe_excess and the knee (-l1 sin theta, l1 cos theta) of
    horizon.hfe_angle: feet all around the HFE (r >= 0, as the kernel's callers clamp it), in
    and out of reach, for both knee directions; and a leg whose range is not inside
    (-pi / 2, pi / 2) takes the angle's path (no sector) with the same result."""
    from locoplan.planning import horizon

    l1, l2 = 0.35, 0.35
    hips = np.zeros((4, 6))
    hips[:, 3:5] = [[-0.723, 1.072], [-1.072, 0.723], [-1.072, 0.723], [-2.0, 1.9]]
    hips[:, 5] = [1.0, -1.0, 1.0, -1.0]
    lims = kernel.range_sectors(hips)
    assert np.isfinite(lims[:3]).all() and np.isnan(lims[3]).all()
    rng = np.random.default_rng(5)
    u = rng.uniform(-0.8, 0.8, 4000)
    r = np.abs(rng.uniform(-0.8, 0.8, 4000))
    inside = 0
    for f in range(4):
        theta = horizon.hfe_angle(np.column_stack([u, np.zeros_like(u)]), r, 0.0, l1, l2,
                                  hips[f, 5])
        ref = horizon.hfe_excess(np.column_stack([u, np.zeros_like(u)]), r, 0.0, l1, l2,
                                 hips[f, 3], hips[f, 4], hips[f, 5])
        for k in range(len(u)):
            ex, ku, kr = kernel._hfe(u[k], r[k], float(np.hypot(u[k], r[k])), l1, l2, hips,
                                     lims, f)
            assert ex == pytest.approx(ref[k], abs=1e-12)
            assert (ku, kr) == pytest.approx((-l1 * np.sin(theta[k]), l1 * np.cos(theta[k])),
                                             abs=1e-12)
            inside += ex == 0.0
    assert 0 < inside < 4 * len(u)  # both paths ran


@pytest.mark.parametrize("terrain", ["stairs", "gap", "hurdle"])
def test_compiled_foothold_checks_match_numpy(terrain):
    """The initial guess's foothold search scores its cells with kernel.foothold_checks; the
    numpy HorizonModel.foothold_checks is its reference: the same dip and next-swing excess, to
    rounding, for every leg over a grid of cells around the nominal feet (cells before and on
    risers, edges and holes, so both terms are non-zero somewhere)."""
    cfg = compose_config([f"terrain={terrain}"])
    robot, hm, _cm, planner, _gait, _ = build(cfg)
    model = planner.model
    R = np.eye(2)
    params, hips, grid = planner.kernel_model(R, 0.0)
    grids = planner.kernel_grids()
    key = {"stairs": "first_step", "gap": "gap_x", "hurdle": "hurdle_x"}[terrain]
    obstacle_x = float(cfg.terrain[key])  # [m] the first riser, the gap's near edge, the bar
    dips, nexts = [], []
    for com_x in (obstacle_x - 0.6, obstacle_x - 0.35, obstacle_x - 0.1):
        com = np.array([com_x, 0.0])
        feet = np.array([[com_x + robot.nominal_feet[leg][0], robot.nominal_feet[leg][1],
                          0.0] for leg in ("lf", "lh", "rh", "rf")])
        feet[:, 2] = hm.height(feet[:, 0], feet[:, 1])
        for i in range(4):
            gx, gy = np.meshgrid(np.arange(-0.2, 0.21, 0.02), np.arange(-0.1, 0.11, 0.04))
            X, Y = feet[i, 0] + gx.ravel(), feet[i, 1] + gy.ravel()
            cells = np.column_stack([X, Y, hm.height(X, Y)])
            dip_n, nxt_n = model.foothold_checks(i, cells, com, feet, 0.45, 1.05, R)
            dip_k, nxt_k = kernel.foothold_checks(i, cells, com, feet, 0.45, 1.05, R, grids,
                                                  grid, hips, kernel.range_sectors(hips), params)
            np.testing.assert_allclose(dip_k, dip_n, rtol=1e-9, atol=1e-12)
            np.testing.assert_allclose(nxt_k, nxt_n, rtol=1e-9, atol=1e-12)
            dips.append(dip_n)
            nexts.append(nxt_n)
    assert (np.concatenate(dips) > 0).any() and (np.concatenate(nexts) > 0).any()
    assert (np.concatenate(dips) == 0).any()
