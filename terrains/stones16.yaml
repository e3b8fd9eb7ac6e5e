resolution: 0.02
z_min: 0.0
z_max: 0.3
start:
- 0.6
- 0.8
goal_x: 3.8
hole_below: 0.05
