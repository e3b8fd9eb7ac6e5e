# Coupled planner (paper.md sections 3, 4, 6): CMA-ES over phase durations, CoP shifts and
# footholds of a receding horizon, all candidates of a generation evaluated in one vectorized call.
name: coupled
horizon: 6               # phases planned ahead: one cycle (T-RO: 6 or 8 steps were no better)
free_durations: true     # CMA-ES optimizes the phase durations (false: the gait's nominal timing)
timing: null             # the planner's own nominal {swing, stance} durations [s]; null: the gait's
cadence: [1.0, 0.85, 0.7, 0.55]  # scales of those durations the initial guess tries, each with
                         # its own foothold search; the objective keeps the best, CMA-ES moves each
                         # duration from there (ours: a faster command needs a faster cadence, not
                         # only longer steps, or the legs run out of reach; paper_stones at
                         # 0.30/0.40 m/s, 20 seeds: [1, 0.7] 16/18, [1, 0.85, 0.7] 17/16, these
                         # 20/20; [1.0]: the nominal timing only, as the paper)
energy_axes: [1.0, 1.0]  # weights of the x and y CoM accelerations in the energy term (ours: equal)
stability_margin: 0.1    # [m] r: CoP this far inside the support polygon (T-RO's 0.1 m)
stability_samples: 3     # CoP samples per phase (ends decide feasibility; our choice)
bounds:
  swing_T: [0.35, 0.9]   # [s] swing duration box (not published; our choice, nominal 0.45)
  stance_T: [0.15, 0.6]  # [s] four-leg stance duration box (not published; our choice, nominal 0.3)
  cop_shift: [0.3, 0.3]  # [m] half-widths of the box of each phase's CoP variable: the shift dp, or
                         # with cop_variables=dcm the DCM end offset (our choice)
  foothold: [0.34, 0.28]   # [m] foothold region x, y (paper: 34 x 28 cm for the coupled planner)
hole_region: [0.54, 0.28] # [m] x, y sizes of the region searched, and of the CMA-ES box, for a
                          # swing whose foothold region holds no solid cell (a gap's middle; the
                          # refinement search); null: never. Ours, beyond the paper (its gaps were
                          # 25 cm at most): 54 cm reaches past a 45 cm gap from a rule point in
                          # its middle; the region term still prices the excess softly
foothold_rule: command   # where a swing foot lands before its shift df: 'command' = CoM at the
                         # phase end + nominal offset + half the stance travel at the commanded
                         # speed (the velocity command x half the time until that leg swings
                         # again, from the candidate's own durations): Raibert's neutral point, so
                         # the leg sweeps about its hip (derived from the model: no stride
                         # constant; our choice). 'neutral' = the same with the candidate's own
                         # touch-down speed: on stones its sway put rule points behind the hip and
                         # 20 of 20 paper_stones seeds ended with a trailing knee at its stop;
                         # 'paper' = CoM + nominal offset + df (paper.md section 3 literally)
foothold_frame: reference  # what the foothold shifts df are relative to: 'com' = each candidate's
                         # own rule point (paper.md section 3: a change of timing or CoP drags every
                         # later foothold along, off the stone the shift had found, so CMA-ES can
                         # only polish its initial guess); 'reference' = the rule points of the
                         # initial guess's CoM, fixed for the replan, the candidate's own rule point
                         # bounding the foothold through the soft 'region' term (ours)
lateral_from_path: true  # footholds' lateral position from the commanded path, not the swaying
                         # CoM (our choice, as the nominal planner)
foothold_search_step: 0.02  # [m] grid of the initial foothold search over the cost map (T-RO's 2 cm grid)
swing_speed_max: 3.2     # [m/s] peak foot speed of a swing as control/swing.py executes it (our
                         # choice, measured: paper_stones at 0.40 m/s with 0.35 s swings, 20 of 20
                         # strict successes, the fastest joint at 10.3 of HyQ's 12 rad/s; the
                         # nominal 0.36 m step of 0.45 s peaks at 1.5 m/s)
leg_clearance: 0.02      # [m] the shank, knee and thigh kept this far above the terrain, on top of
                         # their capsules' radii (the 'clearance' term; our choice: the foot's
                         # landing error, 0.6-1.7 cm in sweeps, moves the leg with it)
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
  terrain: 400.0         # seed eq. 5, cost map at the footholds (our choice: 50 put hind feet
                         # on a 25 cm gap's far edge in 5 of 10 seeds, 150 in 3, 400 in none)
  holes: 10000.0         # ours: per planned foothold in a hole (a trial-ending failure)
  stability: 10000.0     # soft constraint, per metre of violation (authors' 10 000)
  pendulum: 10000.0      # soft constraint, per metre of violation (authors' 10 000)
  region: 10000.0        # soft constraint, per metre outside the foothold region around the
                         # candidate's own rule point (ours; as the authors' soft constraints)
  reach: 10000.0         # soft constraint, per metre a foot on the ground lies beyond robot.leg_reach
                         # from its hip, at either end of a phase (ours)
  swing_speed: 10000.0   # soft constraint, per m/s over swing_speed_max (ours): a long step needs a
                         # long swing (the joints' speed limit)
  clearance: 10000.0     # soft constraint, per metre a leg (shank, knee, thigh) dips below
                         # leg_clearance above the terrain, at either end of a phase on the ground
                         # and along each swing (ours): a hind knee points forward, and a hind foot
                         # planned just before a riser put its shank across the edge
  next_swing: 10000.0    # soft constraint, per metre of HFE excess plus leg dip along each planned
                         # foothold's next swing, one stride on at the commanded speed (ours): a
                         # front foot planned 8 cm before a 14 cm riser could not lift over it with
                         # its HFE in range, a swing beyond the horizon that planned it
  capture: 1000.0        # ours: terminal DCM inside the final support polygon
  box: 10.0              # ours: per scaled unit a CMA-ES sample lies outside its [0, 10] box
cma:                     # paper: population 450-1850, sigma0 0.5-0.85, no cap (minutes per plan,
                         # offline). Online, a replan must end well inside the phase it plans
                         # (median <= 100 ms on one core): the compiled objective (planning/
                         # kernel.py) costs ~0.1 ms a generation, cma's own ask/tell ~3-4 ms, so
                         # the budget buys ~20 generations of 32 (our choice; locoplan bench)
  popsize: 32            # candidates per generation (our choice)
  sigma0: 1.0            # [scaled units; each box spans 10] (our choice)
  sigma_groups:          # multipliers of sigma0 per variable group (cma's CMA_stds; our choice:
                         # 1.0/0.1/1.0 improved the cost less than 0.6/0.05/0.5 at equal budgets)
    duration: 0.6        # 0.2 could not slow a step before a gap: 10/12 gap seeds, 0.6: 12/12
    cop: 0.05
    foothold: 0.5
  max_iter: 20           # generation cap (our choice: at 8 generations CMA-ES improved its initial
                         # guess by a median 12 %, at 40 by 24 %, at 60 of 64 by 50 %)
  patience: 8            # stop after this many generations without a relative gain of tol_rel
  tol_rel: 1.0e-3
  diagonal: false        # diagonal covariance only (cheaper generations)
