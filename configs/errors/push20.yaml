# Pushes of 20 N s on the trunk (issue 13: the coupled planner should keep >= 80 % strict
# success on paper_stones with them): one in every 5 s of walking (errors.world.push_interval),
# horizontal, any direction. Everything else as errors/none (every key still overridable).
defaults:
  - none
  - _self_

world:
  push_impulse: 20.0    # [N s] (HyQ's ~85 kg: a 0.24 m/s change of the CoM velocity)
