# Robustness (issue 13): success rate against pushes on the trunk [N s] (one per 5 s of
# walking, any horizontal direction: errors.world), coupled vs decoupled, on
# the authors' stepping-stone field. 2 planners x 4 values x 20 seeds, strict scoring.
#   locoplan sweep --preset robustness_push --out results/robustness/push
description: success rate against pushes on the trunk [N s] on the authors' stepping-stone field, coupled vs decoupled
overrides:
  - planner=coupled,decoupled
  - terrain=paper_stones
  - errors.world.push_impulse=0,10,20,40
seeds: 20
