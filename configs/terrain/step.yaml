# One step of a given height (issue 15: 10 to 35 cm), up, down, or up onto a block and down again.
name: step
resolution: 0.02        # [m/cell] grid spacing (T-RO: 2 cm)
start: [0.0, 0.0]       # [m] trunk start (x, y)
goal_x: null            # [m] success x; null: 0.8 m past the last edge
hole_below: null        # [m] no holes
width: 2.0              # [m] map extent in y (our choice)
step_x: 0.8             # [m] x of the (first) edge (our choice, as stairs.first_step)
height: 0.20            # [m] step height (issue 15 asks for 10 to 35 cm)
direction: up_down      # up | down | up_down (our choice: both ways in one trial)
length: 1.2             # [m] block length for up_down (our choice: the robot's length plus a
                        #     stride, so all four feet stand on top before the way down)
