name: robustness_delay_stones12
started: '2026-12-21T16:23:47+00:00'
overrides:
- planner=coupled,decoupled
- terrain=stepping_stones
- terrain.pos_jitter=0.12
- errors.actuation.delay=0,0.004,0.008,0.012
seeds: 20
grid:
  base_overrides:
  - terrain=stepping_stones
  - terrain.pos_jitter=0.12
  swept:
    planner:
    - coupled
    - decoupled
    errors.actuation.delay:
    - 0
    - 0.004
    - 0.008
    - 0.012
  points: 8
  trials: 160
trial_fn: locoplan.experiment.trial:run_trial
backend: local
jobs: 2
timeout_s: 900.0
retries: 0
keep: failures
git:
  commit: 7264bfa4a819cee3eb3dbd7d6a613f80bdc6490f
  dirty: false
versions:
  python: 3.11.7
  locoplan: 0.1.0
  numpy: 2.4.6
  scipy: 1.17.1
  mujoco: 4.2.0
  pin: 4.1.0
  cma: 4.6.0
  piqp: 0.7.0
  numba: 0.68.1
  llvmlite: 0.50.0
  opencv-python-headless: 5.1.0.95
  hydra-core: 1.3.8
  omegaconf: 2.3.1
  pandas: 3.1.2
  ray: 2.61.0
base_config:
  robot:
    name: hyq
    xml: hyq
    trunk_body: trunk
    legs:
    - lf
    - rf
    - lh
    - rh
    foot_site: '{leg}_foot'
    foot_radius: 0.02175
    torque_limit: 150.0
    leg_reach: 0.63
    hfe_margin: 0.15
    nominal_q:
      lf:
      - -0.2
      - 0.75
      - -1.5
      rf:
      - -0.2
      - 0.75
      - -1.5
      lh:
      - -0.2
      - -0.75
      - 1.5
      rh:
      - -0.2
      - -0.75
      - 1.5
  terrain:
    name: stepping_stones
    resolution: 0.02
    start:
    - 0.0
    - 0.0
    goal_x: null
    hole_below: 0.05
    width: 2.0
    stone_size: 0.22
    gap: 0.08
    field_length: 1.2
    lane_y: 0.32
    pos_jitter: 0.12
    yaw_jitter: 0.35
    height_jitter: 0.02
    pallet_size:
    - 1.2
    - 0.8
    pallet_height: 0.24
    stone_drop: 0.08
    seed: null
  gait:
    name: crawl
    sequence:
    - lh
    - lf
    - stance
    - rh
    - rf
    - stance
    velocity: 0.15
    swing_duration: 0.45
    stance_duration: 0.3
    step_height: 0.1
  planner:
    name: coupled
    horizon: 6
    free_durations: true
    timing: null
    energy_axes:
    - 1.0
    - 1.0
    stability_margin: 0.1
    stability_samples: 3
    bounds:
      swing_T:
      - 0.35
      - 0.9
      stance_T:
      - 0.15
      - 0.6
      cop_shift:
      - 0.3
      - 0.3
      foothold:
      - 0.34
      - 0.28
    foothold_rule: command
    foothold_frame: reference
    lateral_from_path: true
    foothold_search_step: 0.02
    swing_speed_max: 1.8
    leg_clearance: 0.02
    pendulum_length:
    - 0.48
    - 0.64
    terrain_threshold: 0.8
    terrain_gain: 4.0
    warm_start: false
    cop_variables: dcm
    free_start_cop: true
    weights:
      step_duration: 1.0
      step_length: 50.0
      velocity: 300.0
      energy: 1.0
      terrain: 400.0
      holes: 10000.0
      stability: 10000.0
      pendulum: 10000.0
      region: 10000.0
      reach: 10000.0
      swing_speed: 10000.0
      clearance: 10000.0
      next_swing: 10000.0
      capture: 1000.0
      box: 10.0
    cma:
      popsize: 32
      sigma0: 1.0
      sigma_groups:
        duration: 0.6
        cop: 0.05
        foothold: 0.5
      max_iter: 20
      patience: 8
      tol_rel: 0.001
      diagonal: false
  controller:
    name: wbc
    rate: 250.0
    friction: null
    fz_min: 10.0
    fz_max: 800.0
    force_reg: 0.0001
    load_ramp: 0.06
    kp_pos:
    - 2000.0
    - 2000.0
    - 4000.0
    kd_pos:
    - 400.0
    - 400.0
    - 600.0
    kp_rot:
    - 1000.0
    - 1000.0
    - 1000.0
    kd_rot:
    - 200.0
    - 200.0
    - 200.0
    kp_swing: 2000.0
    kd_swing: 20.0
    kp_joint: 100.0
    kd_joint: 5.0
    servo_loop: true
    early_touchdown: 0.6
    attitude_follow: 1.0
    late_reach_down: 0.06
    late_reach_time: 0.15
    normal_window: 0.1
    normal_band: 0.04
    swing_hfe_margin: 0.05
    apex_window:
    - 0.35
    - 0.65
    swing_clearance: 0.03
    swing_apex_extra: 0.15
    swing_noise_sigmas: 3.0
    stance_reach: 0.66
    stance_rise_rate: 0.2
    reflex_lift: 0.05
  errors:
    map:
      noise_std: 0.0
      offset_x: 0.0
      offset_y: 0.0
      offset_z: 0.0
      offset_yaw: 0.0
      offset_xy: 0.0
      drift_x: 0.0
      drift_y: 0.0
      drift_z: 0.0
      drift_yaw: 0.0
      drift_xy: 0.0
      missing_fraction: 0.0
      missing_patch: 0.1
      rebuild_every: 1
      range: null
    state:
      pos_noise: 0.0
      rot_noise: 0.0
      linvel_noise: 0.0
      angvel_noise: 0.0
      pos_drift: 0.0
      rot_drift: 0.0
      linvel_drift: 0.0
      angvel_drift: 0.0
      pos_drift_rate:
      - 0.0
      - 0.0
      - 0.0
    actuation:
      torque_noise: 0.0
      delay: 0.0
      bandwidth: null
    world:
      push_impulse: 0.0
      push_impulse_min: null
      push_yaw_min: -3.141592653589793
      push_yaw_max: 3.141592653589793
      push_duration: 0.1
      push_interval: 5.0
      friction_range: null
  seed: 0
  sim:
    dt: 0.001
    max_time: 60.0
    settle_time: 1.0
    init_pos_noise: 0.01
    init_rot_noise: 0.02
    fall_height: 0.3
    fall_angle: 0.6
    friction: 0.7
    terrain_geoms: true
  scoring:
    torque_tolerance_s: 0.02
    joint_range_tolerance: 0.01
    joint_speed_limit: 12.0
    joint_speed_tolerance: 1.0
    shank_contact_tolerance_s: 0.2
    foot_drop_tolerance: 0.1
    knee_radius: 0.06
  costmap:
    window: 0.12
    weights:
      height_deviation: 1.0
      slope: 1.0
      curvature: 1.0
    height_deviation:
      flat: 0.01
      max: 0.06
    slope:
      flat: 0.1
      max: 1.22
    curvature:
      flat: 0.5
      max: 5.0
    footprint:
      tolerance: 0.01
      edge_step: 0.05
previous_runs: []
