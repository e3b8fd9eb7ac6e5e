# Issue 15's harder terrains (results/hard/stairs): stairs up and down against riser height [m] on
# 30 cm treads, coupled vs the published-style decoupled baseline, strict scoring, 20 seeds a
# point. The same defaults as every other terrain.
#   locoplan sweep --preset hard_stairs --jobs 2 --out results/hard/stairs
description: stairs up and down against riser height [m] on 30 cm treads
overrides:
  - planner=coupled,decoupled
  - terrain=stairs
  - terrain.rise=0.10,0.14,0.18
  - terrain.tread=0.30
  - terrain.direction=up_down
seeds: 20
