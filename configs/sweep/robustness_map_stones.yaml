# robustness_map's grid on the stepping stones at their largest jitter of the stones sweep
# (pos_jitter 0.12 m): map offset_xy [m] (seeded direction) x height noise_std [m], coupled vs
# decoupled, 20 seeds (640 trials). A preset is one grid, so this terrain has its own.
#   locoplan sweep --preset robustness_map_stones --out results/robustness/stepping_stones
description: success against the map's offset [m] and height noise [m], coupled vs decoupled, stepping_stones jitter 0.12 m
overrides:
  - planner=coupled,decoupled
  - terrain=stepping_stones
  - terrain.pos_jitter=0.12
  - errors.map.offset_xy=0,0.02,0.04,0.06
  - errors.map.noise_std=0,0.01,0.02,0.03
seeds: 20
