# The decoupled baseline as published (W15 with its footstep planner; paper.md section 11), the
# planner the paper beat (locoplan/planning/decoupled.py says how each stage maps onto W15's):
# footholds first, by the cost map inside the 20 x 23.5 cm region along the commanded path, with
# its own hand-set timing; then the CoM with the footholds and the timing fixed (accelerations,
# w_y = 1.5 w_x, ZMP 6 cm inside the support polygon). Where W15 is silent: our choice, said so.
# Nothing here is the coupled planner's own ingredient (no velocity, step, pendulum, region, reach or swing-speed term).
name: decoupled
horizon: 6               # phases planned ahead: one cycle, as the coupled planner (W15 replanned
                         # at about 0.5 Hz for goals up to 5 m; a cycle is 2.4 s here)
free_durations: false    # W15: timing fixed (hand-tuned per terrain)
timing:                  # W15's own timing, inside the published ranges (T-RO: swing 0.5-0.7 s,
  swing: 0.5             # four-leg stance 0.05-1.4 s): the fastest published swing, and a stance
  stance: 0.2            # that makes the cycle 2.4 s, the coupled planner's nominal cycle, so both
                         # take the same stride at the same command (our choice; one setting for
                         # every terrain: W15 tuned per terrain, we do not tune the baseline)
cadence: [1.0]           # its timing as set, never rescaled
energy_axes: [1.0, 1.5]  # W15: CoM accelerations with w_y = 1.5 w_x
stability_margin: 0.06   # [m] W15: ZMP inside the support triangle shrunk by d = 6 cm
stability_samples: 3     # CoP samples per phase (ends decide feasibility; our choice)
bounds:
  swing_T: [0.35, 0.9]   # [s] unused: durations are fixed (planner.timing)
  stance_T: [0.05, 1.4]  # [s] unused: durations are fixed (planner.timing)
  cop_shift: [0.3, 0.3]  # [m] half-widths of the box of each phase's CoP variable (the DCM end
                         # offset, as the coupled planner; our choice)
  foothold: [0.20, 0.235]  # [m] foothold region x, y (W15: 20 x 23.5 cm)
foothold_frame: com      # unused: footholds are fixed before the CoM is planned
foothold_rule: command   # nominal footholds of the commanded body path: CoM + nominal offset + half
                         # the stance travel at the commanded speed (W15's body-relative nominal
                         # stance; our reading)
lateral_from_path: true  # nominal footholds laterally from the commanded path (W15's body path)
foothold_search_step: 0.02  # [m] grid of the foothold search (W15's 4 x 4 cm voxels; we search the
                            # 2 cm cost map as the coupled planner does: no disadvantage)
swing_speed_max: 1.8     # [m/s] peak foot speed of a swing as control/swing.py executes it (our
                         # choice: a 1.9 m/s swing drove a KFE to 13 rad/s, past HyQ's 12 rad/s; the
                         # nominal 0.36 m step of 0.45 s peaks at 1.5 m/s)
leg_clearance: 0.0       # [m] unused: the 'clearance' weight is 0
pendulum_length: [0.48, 0.64]  # [m] unused (weight 0)
terrain_threshold: 0.8   # cost-map value above which the quadratic penalty applies (authors)
terrain_gain: 4.0        # gain of that quadratic penalty (as the coupled planner)
warm_start: false        # (paper: no)
cop_variables: dcm       # CoP entries as DCM end offsets (ours, as the coupled planner: same
                         # trajectories, better conditioned)
free_start_cop: true     # first plan (robot standing): the CoP may start anywhere in the support
                         # polygon (as the coupled planner)
weights:                 # the CoM stage's objective
  step_duration: 0.0     # W15: no timing term
  step_length: 0.0       # W15: no step term
  velocity: 0.0          # W15: no velocity term (the footholds carry the body forward)
  energy: 1.0            # W15: CoM accelerations (energy_axes weighs y 1.5 x)
  terrain: 0.0           # footholds are fixed: a constant
  holes: 0.0             # footholds are fixed: a constant
  stability: 10000.0     # ZMP in the shrunk polygon: W15's hard constraint as a stiff soft one
  pendulum: 0.0          # the coupled planner's preview-model term: not W15's
  region: 0.0            # footholds are fixed
  reach: 0.0             # the coupled planner's kinematic term: not W15's
  clearance: 0.0         # the coupled planner's leg-terrain term: not W15's
  next_swing: 0.0        # the coupled planner's look-ahead: not W15's
  swing_speed: 0.0       # footholds and timing are fixed before the CoM stage: a constant
  capture: 1000.0        # terminal DCM inside the final support polygon (W15 planned to rest at
                         # the goal; our receding horizon ends where it could stop)
  box: 10.0              # per scaled unit a CMA-ES sample lies outside its [0, 10] box
cma:                     # the same search as the coupled planner, on the CoP variables only
  popsize: 32
  sigma0: 1.0
  sigma_groups:
    duration: 0.6        # unused (durations fixed)
    cop: 0.05
    foothold: 0.5        # unused (footholds fixed)
  max_iter: 20
  patience: 8
  tol_rel: 1.0e-3
  diagonal: false
