# Stepping stones between a start and an end pallet over a pit (paper.md section 8).
# World: pit floor at z = 0, start pallet centred on (0, 0), stones in two lanes under the feet.
name: stepping_stones
resolution: 0.02        # [m/cell] grid spacing (T-RO: 2 cm)
start: [0.0, 0.0]       # [m] trunk start (x, y), on the start pallet
goal_x: null            # [m] success x; null: the end pallet's centre
hole_below: 0.05        # [m] below this is the pit floor: stepped_in_gap (our choice)
width: 2.0              # [m] map extent in y (our choice)
stone_size: 0.22        # [m] side of the square stones (paper: 22 x 22 cm)
gap: 0.08               # [m] least gap between stone edges along x (our choice)
field_length: 1.2       # [m] from the start pallet's front to the end pallet's back (our choice)
lane_y: 0.32            # [m] lanes at y = +-lane_y, under the nominal feet (our choice)
pos_jitter: 0.03        # [m] uniform +- jitter of each stone's x and y (our choice)
yaw_jitter: 0.35        # [rad] uniform +- turn of each stone (paper: "turned"; value our choice)
height_jitter: 0.02     # [m] uniform +- jitter of each stone's top (our choice)
pallet_size: [1.2, 0.8] # [m] start and end pallets, length x width (paper)
pallet_height: 0.24     # [m] pallet tops above the pit floor (paper: floor 24 cm below)
stone_drop: 0.08        # [m] stone tops below the pallet tops (paper: 8 cm)
seed: null              # field seed; null: drawn from the trial rng (our choice)
