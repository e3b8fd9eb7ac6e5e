# The speed frontier's ablation (results/frontier_ablation): the same grid as `frontier` for the
# initial guess alone (no CMA-ES) and for coupled with the durations fixed at the gait's timing
# (one cadence), so that what the optimizer and the free durations buy at faster commands is
# measured, not claimed. Compare with results/frontier (coupled, decoupled).
#   locoplan sweep --preset frontier_ablation --out results/frontier_ablation
description: strict success and speed against the velocity command on paper_stones, the guess alone and fixed durations
overrides:
  - planner=coupled_guess,coupled_fixed_T
  - terrain=paper_stones
  - gait.velocity=0.10,0.15,0.20,0.25,0.30,0.35,0.40,0.45,0.50
seeds: 20
