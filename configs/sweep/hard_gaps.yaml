# Issue 15's harder terrains (results/hard/gaps): gaps wider than the stride, against width [m],
# coupled vs the published-style decoupled baseline, strict scoring, 20 seeds a point. The same
# defaults as every other terrain.
#   locoplan sweep --preset hard_gaps --jobs 2 --out results/hard/gaps
description: gaps wider than the stride, against width [m]
overrides:
  - planner=coupled,decoupled
  - terrain=gap
  - terrain.gap_width=0.35,0.40,0.45
seeds: 20
