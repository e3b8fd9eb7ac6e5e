# The world is not the map (issue 13): seeded error models between the true world (what MuJoCo
# simulates) and what the planner and controller read. `none`: every model off, the shipped
# scenario is exact. Each block is owned by one module; every value is sweepable like any key.
map:           # the height map the planner sees (locoplan/perturb/map.py); the simulator keeps
               #   the true terrain. Every value here is "off"; each model is our choice
  noise_std: 0.0          # [m] per-cell Gaussian height noise sigma, drawn afresh for the cells
                          #   each rebuild sees (rebuild_every: 0: once per trial)
  offset_x: 0.0           # [m] the whole map shifted along x (a localization error)
  offset_y: 0.0           # [m] ... along y
  offset_z: 0.0           # [m] ... and up: the map reads this much higher than the ground
  offset_yaw: 0.0         # [rad] ... and turned about the terrain's start
  offset_xy: 0.0          # [m] a horizontal shift of this length in a direction drawn from the
                          #   seed, added to offset_x, offset_y
  drift_x: 0.0            # [m/m] offset along x added per metre walked (the CoM's path length),
                          #   entering the map at its rebuilds
  drift_y: 0.0            # [m/m] ... along y
  drift_z: 0.0            # [m/m] ... up
  drift_yaw: 0.0          # [rad/m] ... turn about the start
  drift_xy: 0.0           # [m/m] horizontal drift of this rate in a seeded direction
  missing_fraction: 0.0   # [-] fraction of the cells with no data (at most 0.9), in square
                          #   patches at seeded places, filled from their neighbours (inpainting)
  missing_patch: 0.1      # [m] side of one missing patch
  rebuild_every: 1        # [phases] the map is rebuilt at every k-th replan (the first included);
                          #   0: the map of the start is kept for the whole trial
  range: null             # [m] a rebuild sees only the cells this near the CoM; the others keep
                          #   what was last seen, never-seen cells read flat at the start's
                          #   height; null: it sees the whole map
# The base state the controller and planner read (locoplan/perturb/world.py): the truth plus
# white noise (a fresh draw per component at every control tick) plus a drift (a random walk
# whose std after t seconds is drift * sqrt(t)). An error model, not an estimator; the joint
# angles and velocities, the contact flags, the physics and the scores keep the truth.
state:
  pos_noise: 0.0        # [m] std of the base position's white noise (world x, y, z)
  rot_noise: 0.0        # [rad] std of the orientation's white noise (a world-frame rotation vector)
  linvel_noise: 0.0     # [m/s] std of the base linear velocity's white noise (world frame)
  angvel_noise: 0.0     # [rad/s] std of the angular velocity's white noise (trunk frame, a gyro's)
  pos_drift: 0.0        # [m/sqrt(s)] random-walk drift of the base position
  rot_drift: 0.0        # [rad/sqrt(s)] random-walk drift of the orientation
  linvel_drift: 0.0     # [m/s/sqrt(s)] random-walk drift of the linear velocity
  angvel_drift: 0.0     # [rad/s/sqrt(s)] random-walk drift of the angular velocity
  pos_drift_rate: [0.0, 0.0, 0.0]  # [m/s] constant drift of the position (world x, y, z), from t=0
# The torques the joints receive (locoplan/perturb/world.py): the command of `delay` ago, plus
# white noise, clipped at robot.torque_limit, through a first-order motor lag. The torque-limit
# score keeps reading the commanded torque (before any of this).
actuation:
  torque_noise: 0.0     # [N m] std of each joint's torque noise, a fresh draw per control tick
  delay: 0.0            # [s] the command reaches the joints this much later: a whole number of
                        #   control periods (1/controller.rate: 0.004 s at 250 Hz), e.g. 0.008
                        #   = 2 ticks; the first command fills the delay line
  bandwidth: null       # [Hz] first-order motor cutoff f_c (time constant 1/(2 pi f_c), exact at
                        #   sim.dt); null: an ideal motor
# The world (locoplan/perturb/world.py): pushes on the trunk, the terrain's friction per trial.
world:
  push_impulse: 0.0     # [N s] push magnitude (the largest with push_impulse_min); 0: no pushes
  push_impulse_min: null   # [N s] the smallest: magnitudes uniform in [min, push_impulse];
                           #   null: every push is push_impulse
  push_yaw_min: -3.141592653589793  # [rad] push direction, horizontal, world frame (0: +x, the
  push_yaw_max: 3.141592653589793   #   walking direction; pi/2: to the left): uniform in [min, max]
                                    #   (our choice: any direction)
  push_duration: 0.1    # [s] the force impulse/duration is held this long on the trunk's centre
                        #   of mass (rounded to whole control ticks) (our choice)
  push_interval: 5.0    # [s] one push in each push_interval of walking after sim.settle_time, at
                        #   a uniform time within it (our choice: ~3 pushes on paper_stones)
  friction_range: null  # [-] [lo, hi]: the terrain's mu drawn uniform per trial (replaces
                        #   sim.friction); the controller's cones keep controller.friction or
                        #   sim.friction: it does not know the drawn mu. null: sim.friction
