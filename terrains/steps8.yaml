resolution: 0.02
z_min: 0.0
z_max: 0.255
start:
- 0.6
- 0.8
goal_x: 4.2
hole_below: null
