# HyQ (paper.md section 9). The kinematics and inertias live in locoplan/robot/hyq.xml.
name: hyq
xml: hyq                 # locoplan/robot/<xml>.xml, or a path to an MJCF file
trunk_body: trunk        # the floating-base body
legs: [lf, rf, lh, rh]   # leg prefixes: joints <leg>_haa_joint, <leg>_hfe_joint, <leg>_kfe_joint
foot_site: "{leg}_foot"  # site (and geom) at each foot centre
foot_radius: 0.02175     # [m]
torque_limit: 150.0      # [N m] per joint
leg_reach: 0.63          # [m] HFE joint to foot centre the planner lets a leg stretch to (our
                         # choice: 0.51 m standing, KFE 1.5 rad; 0.63 m is KFE 0.87 rad, its stop
                         # 0.35 rad is 0.685 m: margin for the trunk's pitch and tracking errors)
hfe_margin: 0.15         # [rad] the planner keeps each HFE this far inside its range (our choice:
                         # a hind foot planned ahead of a compressed leg stepping down onto a
                         # stone drove its HFE 0.01 rad past -1.222 rad; the executed trunk pitch
                         # and tracking errors add up to about 0.1 rad)
# Nominal posture (paper.md section 9): [rad]
nominal_q:
  lf: [-0.2, 0.75, -1.5]
  rf: [-0.2, 0.75, -1.5]
  lh: [-0.2, -0.75, 1.5]
  rh: [-0.2, -0.75, 1.5]
