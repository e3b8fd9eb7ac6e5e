# A bar across the path (issue 15: 5 to 25 cm high): the feet and shanks must clear it in swing,
# the trunk pass above it. Flat ground on both sides.
name: hurdle
resolution: 0.02        # [m/cell] grid spacing (T-RO: 2 cm)
start: [0.0, 0.0]       # [m] trunk start (x, y)
goal_x: null            # [m] success x; null: 0.8 m past the bar
hole_below: null        # [m] no holes
width: 2.0              # [m] map extent in y (our choice)
hurdle_x: 0.8           # [m] x of the bar's near face (our choice)
height: 0.20            # [m] bar height (issue 15 asks for 5 to 25 cm)
thickness: 0.06         # [m] bar thickness along x (our choice: a wooden beam; at least one
                        #     map cell)
