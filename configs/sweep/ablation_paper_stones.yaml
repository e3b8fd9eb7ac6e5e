# Ablation (results/ablation/paper_stones): the same trials with one ingredient of the coupled planner
# switched off, and both baselines (issue 10). 20 seeds per point, strict scoring.
#   locoplan sweep --preset ablation_paper_stones --out results/ablation/paper_stones
description: ablation on the authors' stepping-stone field
overrides:
  - planner=coupled_guess,coupled_fixed_T,coupled_small_box,coupled,decoupled,decoupled_v1
  - terrain=paper_stones
seeds: 20
