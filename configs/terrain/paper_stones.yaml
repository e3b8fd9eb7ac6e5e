# The authors' stepping-stone field (paper.md section 10): 7 turned 22 cm stones between a start
# and an end platform over a pit. The rectangles themselves are fixed in
# locoplan/terrain/paper_stones.py, as listed, with the listed x + 0.12 (our reading of "centres
# before a 0.12 m x-offset": the server added 0.12 m to every x) and the tops shifted by -0.14.
# World: platforms at z 0, stone tops at -0.08, floor at -0.24; start platform centred on
# (0.12, 0) (x -0.48..0.72); end platform near edge x 1.73.
name: paper_stones
resolution: 0.02        # [m/cell] grid spacing (T-RO: 2 cm)
start: [0.12, 0.0]      # [m] trunk start (x, y): the start platform's centre, feet 0.23 m from
                        #   its front and back edges and 0.08 m from its sides (our choice)
goal_x: null            # [m] success x; null: 0.6 m onto the end platform, x 2.33 (our choice:
                        #   hind feet 0.37 m + half a 0.36 m stride + 5 cm behind the CoM)
hole_below: -0.16       # [m] below this is the pit floor: stepped_in_gap (our choice: halfway
                        #   between the floor -0.24 and the stone tops -0.08)
width: 2.0              # [m] map extent in y (our choice; the platforms are 1.2 m wide at most)
end_extension: 0.4      # [m] end platform lengthened along +x to x 2.93, 0.6 m past the goal,
                        #   so all four feet stand on it at the goal (paper: "our choice")
pos_jitter: 0.0         # [m] uniform +- jitter of each stone's x and y (0: the authors' field)
yaw_jitter: 0.0         # [rad] uniform +- jitter of each stone's yaw (0: the authors' field)
seed: null              # jitter seed; null: drawn from the trial rng (only when a jitter > 0)
