# A pallet climb: two stacked steps (paper.md section 8: two 10 cm steps in simulation).
name: pallet
resolution: 0.02        # [m/cell] grid spacing (T-RO: 2 cm)
start: [0.0, 0.0]       # [m] trunk start (x, y)
goal_x: null            # [m] success x; null: 0.8 m onto the top
hole_below: null        # [m] no holes
width: 2.0              # [m] map extent in y (our choice)
first_step: 0.8         # [m] x of the first step's edge (our choice)
step_height: 0.10       # [m] height of each step (paper, simulation)
steps: 2                # number of stacked steps (paper, simulation)
step_depth: 0.4         # [m] depth of each lower step (our choice)
