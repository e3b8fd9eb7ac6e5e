# Ablation (results/ablation/gap30): the same trials with one ingredient of the coupled planner
# switched off, and both baselines (issue 10). 20 seeds per point, strict scoring.
#   locoplan sweep --preset ablation_gap30 --out results/ablation/gap30
description: ablation on a 30 cm gap
overrides:
  - planner=coupled_guess,coupled_fixed_T,coupled_small_box,coupled,decoupled,decoupled_v1
  - terrain=gap
  - terrain.gap_width=0.30
seeds: 20
