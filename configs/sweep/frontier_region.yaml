# The speed frontier in the baseline's foothold region (results/frontier_region): the grid of
# `frontier` for the coupled planner searching the decoupled baseline's 20 x 23.5 cm region
# (ablation (c)), so that what the 34 x 28 cm region buys at faster commands is measured beside
# what CMA-ES and the free durations buy (results/frontier_ablation) and the default
# (results/frontier).
#   locoplan sweep --preset frontier_region --out results/frontier_region
description: strict success and speed against the velocity command on paper_stones, coupled in the baseline's region
overrides:
  - planner=coupled_small_box
  - terrain=paper_stones
  - gait.velocity=0.10,0.15,0.20,0.25,0.30,0.35,0.40,0.45,0.50
seeds: 20
