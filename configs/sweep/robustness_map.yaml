# How much map error the planners tolerate (issue 13, results/robustness/paper_stones): the
# planner plans on a map shifted by offset_xy [m] in a seeded horizontal direction, with per-cell
# height noise of sigma noise_std [m] redrawn at every replan; the simulator keeps the true
# field. 2 planners x 4 offsets x 4 noises x 20 seeds (640 trials). The same grid on jittered
# stepping stones: preset robustness_map_stones.
#   locoplan sweep --preset robustness_map --out results/robustness/paper_stones
description: success against the map's offset [m] and height noise [m], coupled vs decoupled, paper_stones
overrides:
  - planner=coupled,decoupled
  - terrain=paper_stones
  - errors.map.offset_xy=0,0.02,0.04,0.06
  - errors.map.noise_std=0,0.01,0.02,0.03
seeds: 20
