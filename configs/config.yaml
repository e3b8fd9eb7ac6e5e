# locoplan scenario: robot, terrain, gait, planner, controller.  Override any key from the
# command line, Hydra-style:  locoplan plan terrain=flat seed=3 gait.velocity=0.2
defaults:
  - robot: hyq
  - terrain: paper_stones        # the authors' stepping-stone field (paper.md section 10)
  - gait: crawl
  - planner: coupled
  - controller: wbc
  - errors: none               # map, state, actuation and world errors (issue 13): off
  - _self_

seed: 0                 # trial seed: initial-state perturbation, terrain jitter, CMA-ES

sim:
  dt: 0.001             # [s] MuJoCo time step (1 kHz)
  max_time: 60.0        # [s] a trial that has not reached the goal by then ends as "timeout"
  settle_time: 1.0      # [s] standing, shifting the CoM into the first support, before the first step
  init_pos_noise: 0.01  # [m] std of the initial base x/y perturbation (our choice)
  init_rot_noise: 0.02  # [rad] std of the initial roll/pitch/yaw perturbation (our choice)
  fall_height: 0.30     # [m] trunk below this height above the ground under it: fell (our choice)
  fall_angle: 0.6       # [rad] |roll| or |pitch| beyond this: fell (our choice)
  friction: 0.7         # the terrain's mu: sliding friction of every contact with the ground
                        #   (paper/T-RO: 0.7); the controller's cones use it unless
                        #   controller.friction is set
  terrain_geoms: true   # collide with the terrain's exact blocks (box geoms: vertical edges)
                        #   instead of the hfield, where the generator gives blocks (flat, gap,
                        #   stairs, pallet, stepping_stones, paper_stones, step, hurdle; not
                        #   ramp, image); the planner's map is the grid either way. false: the
                        #   hfield of the grid's nodes (a vertical edge is a one-cell slope; our
                        #   choice: the paper's stones and pallets are solids; the results before
                        #   session 8 ran on the hfield)

# What counts as a success (paper.md section 8: crossing "without stepping into a gap and
# without hitting torque or kinematic limits"). A limit exceeded beyond its tolerance ends the
# trial at once as torque_limit or joint_limit; null: recorded in trial.json, never ends a trial.
scoring:
  torque_tolerance_s: 0.02     # [s] a joint's demanded torque (before clipping) beyond
                               #   robot.torque_limit for longer than this without a break:
                               #   torque_limit (our choice: 5 control ticks at 250 Hz)
  joint_range_tolerance: 0.01  # [rad] a joint further than this past its range (the URDF's):
                               #   joint_limit (our choice). The MJCF's stops are MuJoCo's soft
                               #   limit constraints: 150 N m held into a stop of a leg in the air
                               #   goes 0.008 (HAA), 0.023 (HFE), 0.25 rad (KFE) past it
  joint_speed_limit: 12.0      # [rad/s] per joint (paper.md section 9: 12 rad/s in the model)
  joint_speed_tolerance: 1.0   # [rad/s] a joint faster than the limit plus this: joint_limit
                               #   (our choice; walking at 0.15 m/s peaks at 7.5-9.5 rad/s)
  shank_contact_tolerance_s: 0.2  # [s] a shank touching the terrain is counted
                               #   (shank_contact_ticks); one touching it for longer than this
                               #   without a break ends the trial as fell: the leg, not the foot,
                               #   carries the robot (our choice). A thigh or the trunk touching
                               #   ends it as fell at once.
  foot_drop_tolerance: 0.10    # [m] a foot touching the terrain this far below the lower of
                               #   its lift-off ground and its planned foothold: stepped_in_gap
                               #   (slid down a wall, whatever terrain.hole_below says) (our
                               #   choice: controller.late_reach_down 0.06 m plus 4 cm)
  knee_radius: 0.06            # [m] a thigh or shank contact this near the knee joint is a knee
                               #   contact (knee_contact_ticks): the thigh capsule's end (4 cm
                               #   radius, 2 cm past the knee) plus 2 cm (our choice)

# Terrain cost map (paper.md section 5); the planner reads it through the terrain's CostMap.
costmap:
  window: 0.12          # [m] side of the square window (authors' value): the nodes within
                        #   +-window/2 of the cell, at any resolution (7 cells at 2 cm, 3 at 4 cm)
  weights: {height_deviation: 1.0, slope: 1.0, curvature: 1.0}   # combined, normalized (our choice)
  height_deviation: {flat: 0.01, max: 0.06}   # [m] RMS deviation from the window mean: log-barrier
                                              #   f_flat, f_max (authors' values)
  slope: {flat: 0.1, max: 1.22}               # [rad] f_max = 70 deg (paper); f_flat our choice
  curvature: {flat: 0.5, max: 5.0}            # [1/m] convexity (-laplacian at window scale;
                                              #   bowls cost 0) (our choice)
  footprint:            # cells where the foot sphere would overhang a drop cost 0.8-1 (ours)
    tolerance: 0.01     # [m] added to robot.foot_radius: landing error (max foothold error
                        #   measured in sweeps: 0.6-1.7 cm) (our choice)
    edge_step: 0.05     # [m] a drop deeper than this next to a node makes it an edge (our
                        #   choice: shallower drops the swing's late reach-down absorbs)
