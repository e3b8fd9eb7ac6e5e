resolution: 0.02
z_min: -0.1
z_max: 0.1
start:
- 0.6
- 1.0
goal_x: 4.2
hole_below: null
