# locoplan's first decoupled baseline, kept as an ablation (results/ablation): footholds first by a
# cost-map search in the smaller region along the commanded path, with the coupled planner's
# nominal timing, then CMA-ES over the CoP variables with footholds fixed, on every coupled cost
# term (velocity tracking included). The baseline as published is planner=decoupled.
name: decoupled_v1
horizon: 6               # phases planned ahead: one cycle (T-RO: 6 or 8 steps were no better)
free_durations: false    # durations fixed at the gait's nominal values
timing: null             # the gait's nominal timing
cadence: [1.0]           # its timing as set, never rescaled
energy_axes: [1.0, 1.0]  # weights of the x and y CoM accelerations in the energy term
stability_margin: 0.1    # [m] r: CoP this far inside the support polygon (T-RO's 0.1 m)
stability_samples: 3     # CoP samples per phase (ends decide feasibility; our choice)
bounds:
  swing_T: [0.35, 0.9]   # [s] unused: durations are fixed at the gait's nominal values
  stance_T: [0.15, 0.6]  # [s] unused: durations are fixed at the gait's nominal values
  cop_shift: [0.3, 0.3]  # [m] half-widths of the box of each phase's CoP variable: the shift dp, or
                         # with cop_variables=dcm the DCM end offset (our choice)
  foothold: [0.20, 0.235]  # [m] foothold region x, y (paper: 20 x 23.5 cm for the decoupled planner)
foothold_frame: com      # unused: footholds are fixed before the CoM is planned
foothold_rule: neutral   # where a swing foot lands before its shift df: 'neutral' = CoM at the
                         # phase end + nominal offset + half the stance travel the candidate plans
                         # (its own touch-down velocity x the time until that leg swings again, from
                         # its own durations), so the leg sweeps about its hip (Raibert's neutral
                         # point, derived from the model: no stride constant; our choice);
                         # 'paper' = CoM + nominal offset + df (paper.md section 3 literally)
lateral_from_path: true  # footholds' lateral position from the commanded path, not the swaying
                         # CoM (our choice, as the nominal planner)
foothold_search_step: 0.02  # [m] grid of the initial foothold search over the cost map (T-RO's 2 cm grid)
swing_speed_max: 1.8     # [m/s] peak foot speed of a swing as control/swing.py executes it (our
                         # choice: a 1.9 m/s swing drove a KFE to 13 rad/s, past HyQ's 12 rad/s; the
                         # nominal 0.36 m step of 0.45 s peaks at 1.5 m/s)
leg_clearance: 0.0       # [m] unused: the 'clearance' weight is 0
pendulum_length: [0.48, 0.64]  # [m] bounds on |x - p| (preview-model consistency; our choice)
terrain_threshold: 0.8   # cost-map value above which the quadratic penalty applies (authors)
terrain_gain: 4.0        # gain of that quadratic penalty (not published; our choice)
warm_start: false        # start CMA-ES from the previous solution shifted by a phase (paper: no)
cop_variables: dcm       # CoP entries: 'shift' = dp (paper), 'dcm' = offset of the phase-end DCM
                         # from a reference, dp solved in closed form (ours: same trajectories,
                         # without the e^{w t} sensitivity of dp over a 2.4 s horizon)
free_start_cop: true     # first plan (robot standing): the CoP may start anywhere in the support
                         # polygon; from rest a CoP moving linearly from the centre cannot bring
                         # the CoM into the first swing triangle (ours)
weights:                 # ICRA 2017's weights are not published: our choice unless said
  step_duration: 1.0     # seed eq. 4, [1/s^2]
  step_length: 50.0      # seed eq. 4, [1/m^2]
  velocity: 300.0        # T-RO velocity tracking (T-RO's weight 300)
  energy: 1.0            # seed eq. 5, CoM acceleration energy
  terrain: 50.0          # seed eq. 5, cost map at the footholds (T-RO: 30, with its other scales)
  holes: 10000.0         # ours: per planned foothold in a hole (a trial-ending failure)
  stability: 10000.0     # soft constraint, per metre of violation (authors' 10 000)
  pendulum: 10000.0      # soft constraint, per metre of violation (authors' 10 000)
  region: 0.0            # footholds are fixed
  reach: 0.0             # the coupled planner's kinematic term (not in the first baseline)
  clearance: 0.0         # the coupled planner's leg-terrain term (not in the first baseline)
  next_swing: 0.0        # the coupled planner's look-ahead (not in the first baseline)
  swing_speed: 0.0       # footholds and timing are fixed before the CoM stage: a constant
  capture: 1000.0        # ours: terminal DCM inside the final support polygon
  box: 10.0              # ours: per scaled unit a CMA-ES sample lies outside its [0, 10] box
cma:                     # paper: population 450-1850, sigma0 0.5-0.85, no cap: far too slow online
  popsize: 32            # candidates per generation (our choice: bigger generations cost little
                         # more to evaluate, and fewer of them save cma overhead; locoplan bench)
  sigma0: 1.0            # [scaled units; each box spans 10] (our choice)
  sigma_groups:          # multipliers of sigma0 per variable group (cma's CMA_stds; our choice)
    duration: 0.2
    cop: 0.05
    foothold: 0.5
  max_iter: 8            # generation cap (our choice: see locoplan bench, cost vs evaluations)
  patience: 4            # stop after this many generations without a relative gain of tol_rel
  tol_rel: 1.0e-3
  diagonal: false        # diagonal covariance only (cheaper generations)
