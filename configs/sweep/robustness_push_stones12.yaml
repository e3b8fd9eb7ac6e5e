# Robustness (issue 13): success rate against pushes on the trunk [N s] (one per 5 s of
# walking, any horizontal direction: errors.world), coupled vs decoupled, on
# stepping stones scattered by +-12 cm. 2 planners x 4 values x 20 seeds, strict scoring.
#   locoplan sweep --preset robustness_push_stones12 --out results/robustness/push_stones12
description: success rate against pushes on the trunk [N s] on stepping stones scattered by +-12 cm, coupled vs decoupled
overrides:
  - planner=coupled,decoupled
  - terrain=stepping_stones
  - terrain.pos_jitter=0.12
  - errors.world.push_impulse=0,10,20,40
seeds: 20
