# Ablation (results/ablation/stones12): the same trials with one ingredient of the coupled planner
# switched off, and both baselines (issue 10). 20 seeds per point, strict scoring.
#   locoplan sweep --preset ablation_stones12 --out results/ablation/stones12
description: ablation on stepping stones scattered by +-12 cm
overrides:
  - planner=coupled_guess,coupled_fixed_T,coupled_small_box,coupled,decoupled,decoupled_v1
  - terrain=stepping_stones
  - terrain.pos_jitter=0.12
seeds: 20
