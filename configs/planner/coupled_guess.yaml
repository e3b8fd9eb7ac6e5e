# Ablation (a): the coupled planner's initial guess alone, no CMA-ES (results/ablation). The guess:
# nominal durations, footholds by the cost-map search in the foothold region, the DCM-steered CoP.
defaults:
  - coupled
  - _self_
cma:
  max_iter: 0            # no generation: the initial guess is the plan
