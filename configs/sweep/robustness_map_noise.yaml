# Robustness (issue 13): success rate against the map's per-cell height noise sigma [m], coupled vs decoupled, on
# the authors' stepping-stone field. 2 planners x 4 values x 20 seeds, strict scoring. The simulator keeps the true terrain.
#   locoplan sweep --preset robustness_map_noise --out results/robustness/map_noise
description: success rate against the map's per-cell height noise sigma [m] on the authors' stepping-stone field, coupled vs decoupled
overrides:
  - planner=coupled,decoupled
  - terrain=paper_stones
  - errors.map.noise_std=0,0.01,0.02,0.03
seeds: 20
