"""CoupledPlanner.kernel_grids converts the map grids for the compiled objective once per map
(issue 12: a float32 cost map and a broadcast flat map were copied every replan): the grids are
the maps' values, and a new map (set_map, a rebuilt perceived map) is the one planned on."""

from __future__ import annotations

import numpy as np

from locoplan.config import compose_config
from locoplan.planning.rollout import build
from locoplan.scenario import Scenario


def _check(pl, hm, cm):
    z, zfoot, zleg, cost, _ = pl.kernel_grids()
    for got, want in ((z, hm.z), (zfoot, pl.model.foot_ground.z), (zleg, pl.model.leg_ground.z),
                      (cost, cm.total)):
        assert got.dtype == np.float64 and got.flags.c_contiguous and not got.flags.writeable
        assert np.array_equal(got, np.asarray(want, dtype=np.float64))


def test_the_grids_are_the_maps_and_converted_once_per_map():
    _, hm, cm, pl, _, _ = build(compose_config(["terrain=flat"]))  # a broadcast map
    assert cm.total.dtype == np.float32  # the cost map: converted, not viewed
    _check(pl, hm, cm)
    first = pl.kernel_grids()
    assert all(a is b for a, b in zip(first, pl.kernel_grids(), strict=True))


def test_a_new_map_is_the_one_planned_on():
    pl = build(compose_config(["terrain=flat"]))[3]
    pl.kernel_grids()
    other = Scenario(compose_config(["terrain=stairs"]))
    pl.set_map(other.heightmap, other.costmap)
    _check(pl, other.heightmap, other.costmap)
    assert pl.kernel_grids()[0].shape == other.heightmap.z.shape
