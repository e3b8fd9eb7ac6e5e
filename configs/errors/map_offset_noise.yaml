# The map the planner sees shifted by 2 cm in a seeded horizontal direction, with 1 cm per-cell
# height noise redrawn at every replan (issue 13's acceptance case); everything else as errors=none.
#   locoplan plan errors=map_offset_noise seed=3
defaults:
  - none
  - _self_

map:
  offset_xy: 0.02         # [m] horizontal map offset, direction drawn from the seed
  noise_std: 0.01         # [m] per-cell height noise sigma
