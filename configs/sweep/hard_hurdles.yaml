# Issue 15's harder terrains (results/hard/hurdles): a 6 cm thick bar across the path, against its
# height [m], coupled vs the published-style decoupled baseline, strict scoring, 20 seeds a point.
# The same defaults as every other terrain.
#   locoplan sweep --preset hard_hurdles --jobs 2 --out results/hard/hurdles
description: a 6 cm thick bar across the path, against its height [m]
overrides:
  - planner=coupled,decoupled
  - terrain=hurdle
  - terrain.height=0.10,0.20,0.25
seeds: 20
