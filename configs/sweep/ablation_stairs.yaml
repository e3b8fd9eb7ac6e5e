# Ablation (results/ablation/stairs): the same trials with one ingredient of the coupled planner
# switched off, and both baselines (issue 10). 20 seeds per point, strict scoring.
#   locoplan sweep --preset ablation_stairs --out results/ablation/stairs
description: ablation on 14 cm risers, 48 cm treads, up
overrides:
  - planner=coupled_guess,coupled_fixed_T,coupled_small_box,coupled,decoupled,decoupled_v1
  - terrain=stairs
seeds: 20
