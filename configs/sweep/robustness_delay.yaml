# Robustness (issue 13): success rate against the actuation delay [s] (0-3 control ticks at
# 250 Hz: errors.actuation.delay), coupled vs decoupled, on
# the authors' stepping-stone field. 2 planners x 4 values x 20 seeds, strict scoring.
#   locoplan sweep --preset robustness_delay --out results/robustness/delay
description: success rate against the actuation delay [s] on the authors' stepping-stone field, coupled vs decoupled
overrides:
  - planner=coupled,decoupled
  - terrain=paper_stones
  - errors.actuation.delay=0,0.004,0.008,0.012
seeds: 20
