# Whole-body controller (the seed's equation 7): feed-forward torques from QP contact forces plus
# joint PD. Gains are T-RO's where published (paper.md section 7), otherwise our choice.
name: wbc
rate: 250.0              # [Hz] controller rate (T-RO: 250 Hz); torques held between ticks
friction: null           # mu of the linearized friction cones; null: the terrain's
                         #   sim.friction (T-RO: 0.7)
fz_min: 10.0             # [N] minimum normal force of a stance foot (our choice)
fz_max: 800.0            # [N] maximum normal force of a stance foot (our choice)
force_reg: 1.0e-4        # W: force regularization weight (our choice)
load_ramp: 0.06          # [s] a foot is unloaded/loaded over this time around lift-off/touch-down
kp_pos: [2000.0, 2000.0, 4000.0]  # [N/m] CoM position gains x y z (T-RO: 2000; z our choice)
kd_pos: [400.0, 400.0, 600.0]     # [N s/m] (T-RO: 400; z our choice)
kp_rot: [1000.0, 1000.0, 1000.0]  # [N m/rad] trunk orientation (T-RO: 1000)
kd_rot: [200.0, 200.0, 200.0]     # [N m s/rad] (T-RO: 200)
kp_swing: 2000.0         # [N/m] Cartesian swing-foot stiffness (T-RO: 2000)
kd_swing: 20.0           # [N s/m] (T-RO: 20)
kp_joint: 100.0          # [N m/rad] low-gain joint PD (our choice)
kd_joint: 5.0            # [N m s/rad] (our choice)
servo_loop: true         # true: the joint PD (kp_joint, kd_joint) runs at every physics step on
                         #   the tick's joint references, as HyQ's joint boards run it at 1 kHz,
                         #   and errors.actuation.delay delays the command (feed-forward torques,
                         #   references), not the PD; false: the PD is part of the torque held
                         #   over the control period (our choice: true; held, its damping
                         #   overshoots the lower leg within a 4 ms tick, and one tick of delay
                         #   spun a swing knee past its speed limit in every trial)
early_touchdown: 0.6     # a swing foot touching ground past this fraction of the swing has landed (our choice)
attitude_follow: 0.5     # fraction of the stance plane's roll/pitch the trunk follows (paper: 1;
                         #   the planner's model of the trunk uses the same value). Our choice: on
                         #   14 cm stairs the whole plane pitched the trunk 17-19 deg nose up,
                         #   which swung the hind hips back and down, and the forward-pointing hind
                         #   knees met the riser ahead (coupled, 20 seeds: 14/20 at 1.0; 0.7: 19,
                         #   0.5: 18, 0.3: 14, 0: 7, the level trunk leaving the hind legs
                         #   stretched; 10 cm risers on 30 cm treads up and down: 11/20 at 1.0,
                         #   17 at 0.5, 13 at 0.7; paper_stones 20/20 either way)
late_reach_down: 0.06    # [m] a late swing foot keeps reaching down this far (our choice)
late_reach_time: 0.15    # [s] ...over at most this long, then it is taken as landed (our choice)
normal_window: 0.10      # [m] on a perceived map (errors.map) a foot's contact normal is the plane
                         #   fitted to the map over this square around it, as a robot reads its
                         #   elevation map (our choice: 1 cm noise tilts it by ~3 deg, a two-cell
                         #   gradient by ~20); on the true terrain the normal is the terrain's own
normal_band: 0.04        # [m] ...to the nodes within this height of the map under the foot: its
                         #   own surface, not the drop past a stone's edge (our choice)
swing_hfe_margin: 0.05   # [rad] a swing reference that would turn the leg's HFE nearer than this
                         #   to its stop is lowered until it does not (towards the lower of its
                         #   lift-off and touch-down heights); null: off (our choice: scoring ends
                         #   a trial 0.01 rad past the stop)
apex_window: [0.35, 0.65]  # normalized time of the swing apex: the window's start for a leg whose
                         # knee points forward (HyQ's hind legs), its end for one whose knee points
                         # backward (planning/horizon.py apex_time); [0.5, 0.5]: mid-swing
                         # (paper.md section 7). Our choice: at mid-swing apexes a hind foot high ahead of
                         # its hip, or a front foot high behind it, turned the HFE into its stop
                         # (8 of 10 paper_stones seeds); 0.3/0.7 lifted so fast that a flat-ground
                         # trial demanded 182 N m of a stance HFE
swing_clearance: 0.03    # [m] a swing's sole passes this high over an obstacle on its path (ground
                         #   above its lift-off while rising, above its touch-down while coming down):
                         #   the apex moves within apex_window and rises as needed (planning/horizon.py
                         #   swing_shape; our choice: a front foot 9 cm before a 14 cm riser met its
                         #   edge at 12 cm with the late apex)
swing_apex_extra: 0.15   # [m] ...by at most this much above step_height over the path's highest
                         #   ground (our choice)
swing_noise_sigmas: 3.0  # on a map with a height uncertainty sigma (a perceived map, errors.map.noise_std),
                         #   ground along a swing's path must rise this many sigmas above its ends
                         #   before it raises the apex or counts as an obstacle (our choice: the
                         #   highest of the ~50 cells a swing's path crosses on the foot-dilated map is
                         #   ~2-3 sigma above the truth: at 2 cm of noise 0 raised the hind swings to
                         #   15-17 cm and their HFE past its stop); an exact map (sigma 0): no effect
stance_reach: 0.66       # [m] the trunk's height reference is lowered where it would stretch a foot on
                         #   the ground further than this from its HFE joint (null: off; our choice:
                         #   HyQ's knee stop, 0.35 rad, is 0.685 m; 0.66 m is KFE 0.63 rad; the
                         #   planner's own bound, robot.leg_reach 0.63 m, is soft): a hind foot left
                         #   on the ground below a flight of stairs, the trunk raised and pitched by
                         #   the front feet two treads up, straightened its knee into the stop
stance_rise_rate: 0.2    # [m/s] ...and rises back at most this fast (our choice)
reflex_lift: 0.05        # [m] step reflex: a foot hitting something mid-swing retries this much higher (our choice)
torque_margin: 5.0       # [N m] a tick whose torque at a stance joint would pass robot.torque_limit solves
                         #   the force QP again with every stance joint within the limit less this
                         #   (the servo loop's PD moves the torque within a tick); null: off (our
                         #   choice)
joint_margin: 0.05       # [rad] joint limiter: at every physics step the servo loop adds a spring-damper
                         #   torque that pushes back a joint nearer than this to its stop (the MJCF's
                         #   range), as HyQ's controllers keep their joints off the hard stops; its
                         #   torque never takes a joint's total past robot.torque_limit; null: off
                         #   (our choice: scoring ends a trial 0.01 rad past a stop; without it, a
                         #   hind swing at 0.25 m/s folded its HFE onto the stop in 3 of 20
                         #   paper_stones seeds, a front stance HFE under a trunk pitched up the
                         #   stairs in 5 of 20)
joint_stiffness: 3000.0  # [N m/rad] ...per radian inside the margin (our choice: the margin's 0.05 rad
                         #   is then 150 N m, robot.torque_limit, before the stop)
joint_damping: 20.0      # [N m s/rad] ...on the joint's speed towards its stop, inside the margin (our
                         #   choice: about critical for the knee, 0.026 kg m^2, and half the 52 at which
                         #   an explicit damping torque on it is unstable at sim.dt 1 ms)
speed_limit: 10.0        # [rad/s] ...and damps a joint faster than this (null: off; our choice: 2 rad/s
                         #   under the 12 rad/s scoring allows; a front knee folding at lift-off at
                         #   0.30 m/s reached 13-15 rad/s)
speed_damping: 25.0      # [N m s/rad] ...per rad/s beyond it (our choice: half the knee's explicit
                         #   stability bound, as joint_damping)
