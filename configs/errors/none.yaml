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
state: {}      # the base state the controller and planner read (locoplan/perturb/world.py)
actuation: {}  # the torques the joints receive (locoplan/perturb/world.py)
world: {}      # pushes on the trunk, friction drawn per trial (locoplan/perturb/world.py)
