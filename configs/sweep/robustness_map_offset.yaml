# Robustness (issue 13): success rate against the map's rigid horizontal offset [m] (a seeded direction), coupled vs decoupled, on
# the authors' stepping-stone field. 2 planners x 4 values x 20 seeds, strict scoring. The simulator keeps the true terrain.
#   locoplan sweep --preset robustness_map_offset --out results/robustness/map_offset
description: success rate against the map's rigid horizontal offset [m] (a seeded direction) on the authors' stepping-stone field, coupled vs decoupled
overrides:
  - planner=coupled,decoupled
  - terrain=paper_stones
  - errors.map.offset_xy=0,0.02,0.04,0.06
seeds: 20
