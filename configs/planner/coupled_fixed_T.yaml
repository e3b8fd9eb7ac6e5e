# Ablation (b): the coupled planner with the phase durations fixed at the gait's nominal values
# (results/ablation): CMA-ES over the CoP and the footholds only.
defaults:
  - coupled
  - _self_
free_durations: false
cadence: [1.0]           # the nominal timing only (the cadence is a choice of durations)
