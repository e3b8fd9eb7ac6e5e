"""Benchmark: the cost map of a 1000 x 1000 heightmap (target: under 50 ms).

Run with ``pytest tests/bench_costmap.py --benchmark-enable``. No timing is asserted.
"""

import numpy as np
from omegaconf import OmegaConf

from locoplan.paths import configs_dir
from locoplan.terrain import CostMap, HeightMap


def rough_1000(seed: int = 0) -> HeightMap:
    """Rough ground with steps and holes, 1000 x 1000 cells at 2 cm (20 x 20 m)."""
    rng = np.random.default_rng(seed)
    z = rng.normal(0.0, 0.002, (1000, 1000)).cumsum(axis=1)
    z += 0.14 * (np.arange(1000) // 50 % 3)[None, :]
    z[400:450, 300:900] = -1.0
    return HeightMap(z=z, resolution=0.02, hole_below=-0.5, name="bench")


def test_costmap_1000x1000(benchmark):
    hm = rough_1000()
    cfg = OmegaConf.load(configs_dir() / "config.yaml").costmap
    cm = benchmark(CostMap, hm, cfg)
    assert cm.total.shape == (1000, 1000)


def test_cost_lookup_population(benchmark):
    hm = rough_1000()
    cm = CostMap(hm, OmegaConf.load(configs_dir() / "config.yaml").costmap)
    rng = np.random.default_rng(1)
    x, y = rng.uniform(0, 20, (1850, 4)), rng.uniform(0, 20, (1850, 4))
    c = benchmark(cm.cost, x, y)
    assert c.shape == (1850, 4)
