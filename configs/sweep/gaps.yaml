# Success rate against gap width, coupled vs decoupled: 5 widths x 2 planners x 50 seeds.
#   locoplan sweep --preset gaps             (same as the command line below)
#   locoplan sweep planner=coupled,decoupled terrain=gap \
#       terrain.gap_width=0.10,0.15,0.20,0.25,0.30 --name gaps --seeds 50
# One more width tomorrow, without rerunning the rest:
#   locoplan sweep --preset gaps terrain.gap_width=0.10,0.15,0.20,0.25,0.30,0.35 --resume
description: success rate against gap width [m], coupled vs decoupled
overrides:
  - planner=coupled,decoupled
  - terrain=gap
  - terrain.gap_width=0.10,0.15,0.20,0.25,0.30
seeds: 50
