# A flight of stairs (paper.md section 8: 14 cm risers, 48 cm treads).
name: stairs
resolution: 0.02        # [m/cell] grid spacing (T-RO: 2 cm)
start: [0.0, 0.0]       # [m] trunk start (x, y)
goal_x: null            # [m] success x; null: 0.8 m past the last riser
hole_below: null        # [m] no holes
width: 2.0              # [m] map extent in y (our choice)
first_step: 0.8         # [m] x of the first riser (our choice)
rise: 0.14              # [m] riser height (paper)
tread: 0.48             # [m] tread depth (paper)
count: 3                # number of steps (our choice)
direction: up           # up | down | up_down (our choice)
landing: 1.2            # [m] top landing length, for up_down only (our choice)
