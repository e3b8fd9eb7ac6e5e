# The paper's comparison (reference/paper.md section 8): coupled vs decoupled planning on the
# simulated stepping-stone field, 50 seeds each.
#   locoplan sweep --preset paper            (same as the command line below)
#   locoplan sweep planner=coupled,decoupled terrain=stepping_stones --name paper --seeds 50
description: coupled vs decoupled on stepping stones (success rate, speed ratio)
overrides:
  - planner=coupled,decoupled
  - terrain=stepping_stones
seeds: 50
