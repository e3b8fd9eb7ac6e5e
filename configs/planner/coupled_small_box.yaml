# Ablation (c): the coupled planner in the decoupled baseline's 20 x 23.5 cm foothold region
# (results/ablation), instead of its own 34 x 28 cm.
defaults:
  - coupled
  - _self_
bounds:
  foothold: [0.20, 0.235]
hole_region: null        # the baseline has no larger region past a gap: neither does this ablation
