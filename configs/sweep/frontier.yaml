# The speed frontier (results/frontier): strict success against the velocity command on the
# authors' stepping-stone field, coupled vs the published-style decoupled baseline. The frontier is
# the highest command held at >= 90 % strict success.
#   locoplan sweep --preset frontier --out results/frontier
description: strict success and speed against the velocity command on paper_stones
overrides:
  - planner=coupled,decoupled
  - terrain=paper_stones
  - gait.velocity=0.10,0.15,0.20,0.25,0.30,0.35,0.40,0.45,0.50
seeds: 20
