# A terrain from a file: a grayscale PNG (8- or 16-bit, read unchanged; RGB/RGBA with three
# equal colour channels reads as its grey) or a .npy of heights [m]. JPEG is refused (lossy).
# Seen from above; `forward` says which image direction is +x (walking), +y is 90 degrees
# counter-clockwise from it. A sidecar <stem>.yaml beside the file may set any key below but
# path; command-line overrides beat it. See terrains/README.md for a worked example.
name: image
path: null              # file path: absolute, or tried in the working dir, ./terrains/, the shipped terrains/
resolution: 0.02        # [m/pixel] pixel spacing (T-RO grid: 2 cm)
z_min: 0.0              # [m] height of pixel value 0 (images only)
z_max: 0.255            # [m] height of the dtype's maximum, 255 or 65535 (images only)
forward: right          # image direction of +x: right | up | left | down (right: columns along
                        #   +x, top row = largest y)
origin: corner          # world (0, 0): corner = centre of the pixel with the smallest x and y
                        #   (bottom-left for forward: right); center = the map's centre
start: null             # [m] trunk start (x, y) in the origin's frame; null: 0.6 m from the rear
                        #   edge, centred in y (corner), or (0, 0), the map centre (center)
goal_x: null            # [m] success x; null: goal_distance ahead of the start, or 0.6 m before
                        #   the far edge when that is null too
goal_distance: null     # [m] success when the trunk is this far ahead of the start along +x
                        #   (goal_x = start x + goal_distance); give goal_x or this, not both
hole_below: null        # [m] ground below this is a gap floor; null: derived from the map (ground
                        #   more than hole_depth below both the start's and the goal's ground);
                        #   none: no holes
hole_depth: 0.12        # [m] for hole_below null (our choice: the legs reach height differences
                        #   up to about 12 cm, as the start check assumes)
max_pixels: 4000000     # refuse a file of more pixels, from its header, before reading it (our
                        #   choice: 2000 x 2000, 40 x 40 m at 2 cm, about 0.4 GB at ~100 bytes
                        #   per pixel; a 10000 x 10000 PNG of 130 kB took about 10 GB)
