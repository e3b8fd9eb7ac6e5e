# Ablation (results/ablation/gap25): the same trials with one ingredient of the coupled planner
# switched off, and both baselines (issue 10). 20 seeds per point, strict scoring.
#   locoplan sweep --preset ablation_gap25 --out results/ablation/gap25
description: ablation on a 25 cm gap
overrides:
  - planner=coupled_guess,coupled_fixed_T,coupled_small_box,coupled,decoupled,decoupled_v1
  - terrain=gap
  - terrain.gap_width=0.25
seeds: 20
