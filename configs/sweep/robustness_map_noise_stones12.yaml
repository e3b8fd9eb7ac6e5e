# Robustness (issue 13): success rate against the map's per-cell height noise sigma [m], coupled vs decoupled, on
# stepping stones scattered by +-12 cm. 2 planners x 4 values x 20 seeds, strict scoring. The simulator keeps the true terrain.
#   locoplan sweep --preset robustness_map_noise_stones12 --out results/robustness/map_noise_stones12
description: success rate against the map's per-cell height noise sigma [m] on stepping stones scattered by +-12 cm, coupled vs decoupled
overrides:
  - planner=coupled,decoupled
  - terrain=stepping_stones
  - terrain.pos_jitter=0.12
  - errors.map.noise_std=0,0.01,0.02,0.03
seeds: 20
