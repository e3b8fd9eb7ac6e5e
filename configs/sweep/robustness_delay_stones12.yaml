# Robustness (issue 13): success rate against the actuation delay [s] (0-3 control ticks at
# 250 Hz: errors.actuation.delay), coupled vs decoupled, on
# stepping stones scattered by +-12 cm. 2 planners x 4 values x 20 seeds, strict scoring.
#   locoplan sweep --preset robustness_delay_stones12 --out results/robustness/delay_stones12
description: success rate against the actuation delay [s] on stepping stones scattered by +-12 cm, coupled vs decoupled
overrides:
  - planner=coupled,decoupled
  - terrain=stepping_stones
  - terrain.pos_jitter=0.12
  - errors.actuation.delay=0,0.004,0.008,0.012
seeds: 20
