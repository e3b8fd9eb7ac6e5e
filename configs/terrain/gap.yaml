# A gap across the path: flat ground, a gap, then the far side (paper.md section 8).
name: gap
resolution: 0.02        # [m/cell] grid spacing (T-RO: 2 cm)
start: [0.0, 0.0]       # [m] trunk start (x, y)
goal_x: null            # [m] success x; null: 0.8 m past the far edge
hole_below: -0.2        # [m] below this is the gap floor (our choice; between floor and sides)
width: 2.0              # [m] map extent in y (our choice)
gap_x: 0.8              # [m] x of the gap's near edge (our choice)
gap_width: 0.25         # [m] gap width along x (paper: 25 cm)
depth: 0.5              # [m] gap floor below the near side (our choice)
far_side: 0.0           # [m] far side height (paper: 0, also +0.06 higher and -0.12 lower)
