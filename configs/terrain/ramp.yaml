# A ramp (paper.md section 8: 10 degree ramps).
name: ramp
resolution: 0.02        # [m/cell] grid spacing (T-RO: 2 cm)
start: [0.0, 0.0]       # [m] trunk start (x, y)
goal_x: null            # [m] success x; null: 0.8 m past the ramp's end
hole_below: null        # [m] no holes
width: 2.0              # [m] map extent in y (our choice)
ramp_x: 0.8             # [m] x where the ramp starts (our choice)
angle: 0.17453          # [rad] ramp angle (paper: 10 deg)
length: 2.0             # [m] horizontal length of the ramp (our choice)
direction: up           # up | down (our choice)
