# Issue 15's harder terrains (results/hard/steps): one step up onto a 1.2 m block and down,
# against its height [m], coupled vs the published-style decoupled baseline, strict scoring, 20
# seeds a point. The same defaults as every other terrain.
#   locoplan sweep --preset hard_steps --jobs 2 --out results/hard/steps
description: one step up onto a 1.2 m block and down, against its height [m]
overrides:
  - planner=coupled,decoupled
  - terrain=step
  - terrain.height=0.10,0.20,0.30
seeds: 20
