# Flat ground at z = 0 (the control scenario).
name: flat
resolution: 0.02        # [m/cell] grid spacing (T-RO: 2 cm, half HyQ's 4 cm foot)
start: [0.0, 0.0]       # [m] trunk start (x, y)
goal_x: 3.0             # [m] success when the trunk passes this x (our choice)
hole_below: null        # [m] ground below this is a gap floor; null: no holes
width: 2.0              # [m] map extent in y, centred on y = 0 (our choice)
