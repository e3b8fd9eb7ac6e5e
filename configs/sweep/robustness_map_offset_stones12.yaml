# Robustness (issue 13): success rate against the map's rigid horizontal offset [m] (a seeded direction), coupled vs decoupled, on
# stepping stones scattered by +-12 cm. 2 planners x 4 values x 20 seeds, strict scoring. The simulator keeps the true terrain.
#   locoplan sweep --preset robustness_map_offset_stones12 --out results/robustness/map_offset_stones12
description: success rate against the map's rigid horizontal offset [m] (a seeded direction) on stepping stones scattered by +-12 cm, coupled vs decoupled
overrides:
  - planner=coupled,decoupled
  - terrain=stepping_stones
  - terrain.pos_jitter=0.12
  - errors.map.offset_xy=0,0.02,0.04,0.06
seeds: 20
