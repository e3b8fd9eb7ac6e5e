"""Terrains from files: a grayscale PNG (8- or 16-bit) or a ``.npy`` of heights in metres.

Orientation: the file is the terrain seen from above. ``forward`` says which image direction is
+x (the walking direction): ``right`` (the default: columns run along +x, the top row is the
largest y), ``up``, ``left`` or ``down``; +y is 90 degrees counter-clockwise from +x seen from
above (``forward: up``: +y points to the image's left). The array is turned so that the
HeightMap's columns run along +x. ``origin`` places the world origin (0, 0): ``corner`` (the
default) at the centre of the pixel with the smallest x and y (the bottom-left one for
``forward: right``), so turned pixel (row r, column c) of an H-row image sits at
``x = c * resolution``, ``y = (H - 1 - r) * resolution``; ``center`` at the map's centre. ``start``
is given in that frame (null: 0.6 m from the rear edge, centred in y, for ``corner``; (0, 0), the
map centre, for ``center``); the goal is ``goal_x`` or ``start_x + goal_distance`` (not both). A
``.npy`` is read like an image (row 0 is the top), so a PNG and the array ``cv2.imread`` gives of it
agree. JPEG is refused: its lossy compression changes heights by several levels around every edge.

Heights: an image pixel p becomes ``z_min + p / p_max * (z_max - z_min)`` with p_max = 255 or
65535 (the file is read unchanged, no colour conversion); a ``.npy`` holds metres (z_min, z_max
unused). ``hole_below`` null derives the hole threshold from the map (:func:`derive_hole_below`);
``none`` means no holes. Keys may also come from a sidecar ``<stem>.yaml`` beside the file; a key
given on the command line (listed in ``explicit_keys``) beats the sidecar, which beats the config
defaults.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import replace
from pathlib import Path
from typing import Any

import numpy as np

from locoplan.errors import TerrainError
from locoplan.paths import terrain_search_dirs
from locoplan.terrain import validate as v
from locoplan.terrain.heightmap import HeightMap

SIDECAR_KEYS = ("resolution", "z_min", "z_max", "forward", "origin", "start", "goal_x",
                "goal_distance", "hole_below", "hole_depth")
START_INSET = 0.6
"""[m] default start: this far from the rear edge, centred in y (our choice: half a pallet)."""
FORWARD_TURNS = {"right": 0, "up": -1, "left": 2, "down": 1}
"""``forward`` -> quarter turns (np.rot90's k, counter-clockwise) that bring +x to the right."""
ORIGINS = ("corner", "center")
JPEG_MAGIC = b"\xff\xd8\xff"
DEFAULT_MAX_PIXELS = 4_000_000
"""``terrain.max_pixels`` when a config lacks it (configs/terrain/image.yaml says why)."""
BYTES_PER_PIXEL = 100
"""Rough memory a trial takes per map pixel (heights, cost layers, the simulator's height
field): a 10000 x 10000 image took about 10 GB (issue 11)."""


def resolve_path(raw: Any) -> Path:
    """The file named by ``terrain.path``: an absolute path as given; a relative one is looked
    for in the working directory, then in ``./terrains/``, then in locoplan's shipped
    ``terrains/`` (:func:`locoplan.paths.terrain_search_dirs`)."""
    if not isinstance(raw, str) or not raw.strip():
        raise TerrainError(f"{v.key('path')} {raw!r}", "expected the path of a grayscale PNG or "
                           "a .npy of heights (e.g. terrain.path=terrains/steps8.png)")
    p = Path(raw).expanduser()
    tried = [p] if p.is_absolute() else [d / p for d in terrain_search_dirs()]
    for cand in tried:
        if cand.is_file():
            return cand.resolve()
    where = "" if p.is_absolute() else f"; looked for {', '.join(map(str, tried))}"
    raise TerrainError(f"{v.key('path')} '{raw}'", "expected an existing file (a grayscale PNG "
                       f"or a .npy){where}")


def read_sidecar(path: Path) -> dict[str, Any]:
    """The keys of ``<stem>.yaml`` beside ``path``, or {} when there is none."""
    import yaml

    side = path.with_suffix(".yaml")
    if not side.is_file():
        return {}
    what = f"terrain sidecar '{side}'"
    try:
        data = yaml.safe_load(side.read_text(encoding="utf-8"))
    except UnicodeDecodeError:
        raise TerrainError(what, "expected UTF-8 YAML text") from None
    except (OSError, yaml.YAMLError) as exc:
        raise TerrainError(what, "expected readable YAML: " + " ".join(str(exc).split())) from None
    if data is None:
        return {}
    if not isinstance(data, dict):
        raise TerrainError(what, f"expected a mapping of {', '.join(SIDECAR_KEYS)}")
    unknown = sorted(set(data) - set(SIDECAR_KEYS))
    if unknown:
        raise TerrainError(what, f"unknown key(s) {', '.join(map(str, unknown))}; expected "
                           f"{', '.join(SIDECAR_KEYS)}")
    return data


def merge_keys(cfg: Mapping[str, Any], sidecar: Mapping[str, Any],
               explicit_keys: set[str] | None) -> dict[str, Any]:
    """Config keys with the sidecar's values, except keys the user set explicitly."""
    explicit = {k.removeprefix("terrain.").lstrip("+~") for k in explicit_keys or ()}
    out = dict(cfg)
    for k, val in sidecar.items():
        if k not in explicit:
            out[k] = val
    return out


PNG_MAGIC = b"\x89PNG\r\n\x1a\n"


def file_shape(path: Path) -> tuple[int, int] | None:
    """(rows, columns) of the image or .npy at ``path`` from its header alone, without
    decoding it (a 130 kB PNG can hold 10000 x 10000 pixels); None when the header does not say
    (a file the readers below refuse, or a format only OpenCV decodes)."""
    try:
        if path.suffix.lower() == ".npy":
            shape = np.load(path, mmap_mode="r", allow_pickle=False).shape  # the header only
            return (int(shape[0]), int(shape[1])) if len(shape) == 2 else None
        with path.open("rb") as fh:
            head = fh.read(24)
        if head[:8] == PNG_MAGIC and head[12:16] == b"IHDR":  # width, height: big-endian u32
            return int.from_bytes(head[20:24], "big"), int.from_bytes(head[16:20], "big")
        import warnings

        from PIL import Image  # matplotlib's dependency: reads other formats' headers lazily

        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # its own DecompressionBombWarning
            with Image.open(path) as im:
                w, h = im.size
        return int(h), int(w)
    except Exception:  # noqa: BLE001 -- unreadable header: read_heights says what is wrong
        return None


def check_pixels(path: Path, limit: int) -> None:
    """TerrainError when the file at ``path`` holds more than ``limit`` pixels (its header
    says so before anything is decoded or allocated)."""
    shape = file_shape(path)
    if shape is not None and shape[0] * shape[1] > limit:
        raise TerrainError(f"{v.key('path')} '{path}'", f"expected at most {limit} pixels "
                           f"({v.key('max_pixels')}), got {shape[1]} x {shape[0]} = "
                           f"{shape[0] * shape[1]}: crop or downsample it, or raise "
                           f"{v.key('max_pixels')} if the machine has the memory (about "
                           f"{BYTES_PER_PIXEL} bytes per pixel)")


def read_heights(path: Path, z_min: float, z_max: float) -> np.ndarray:
    """Heights [m] in file orientation (row 0 = top = largest y)."""
    what = f"{v.key('path')} '{path}'"
    if path.suffix.lower() == ".npy":
        try:
            arr = np.load(path, allow_pickle=False)
        except (OSError, ValueError) as exc:
            raise TerrainError(what, "expected a NumPy .npy file of heights [m]: "
                               + " ".join(str(exc).split())) from None
        if not isinstance(arr, np.ndarray) or arr.dtype == bool:
            raise TerrainError(what, "expected a numeric 2-D array of heights [m]")
        return v.check_grid(arr, what)
    import cv2

    try:
        with path.open("rb") as fh:
            magic = fh.read(len(JPEG_MAGIC))
    except OSError as exc:
        raise TerrainError(what, f"expected a readable file: {exc.strerror or exc}") from None
    if magic == JPEG_MAGIC or path.suffix.lower() in (".jpg", ".jpeg"):
        raise TerrainError(what, "expected a PNG or a .npy, not a JPEG: its lossy compression "
                           "changes heights by several levels around every edge (save the "
                           "source heights as a 16-bit PNG or a .npy)")
    img = cv2.imread(str(path), cv2.IMREAD_UNCHANGED)
    if img is None:
        raise TerrainError(what, "expected a readable grayscale image (8- or 16-bit PNG) or a "
                           ".npy of heights; OpenCV could not decode it")
    if img.ndim == 3 and img.shape[2] in (3, 4):
        # RGB(A) with three equal colour channels (how several elevation-map tools save grey):
        # the grey value; alpha is ignored. Unequal channels are not heights.
        col = img[:, :, :3]
        if not (np.array_equal(col[:, :, 0], col[:, :, 1])
                and np.array_equal(col[:, :, 0], col[:, :, 2])):
            raise TerrainError(what, "expected a grayscale image, or RGB/RGBA with three equal "
                               "colour channels; its colour channels differ")
        img = np.ascontiguousarray(col[:, :, 0])
    if img.ndim != 2:
        raise TerrainError(what, f"expected a single-channel (grayscale) image, got "
                           f"{img.shape[2] if img.ndim == 3 else img.shape} channels")
    if img.dtype not in (np.uint8, np.uint16):
        raise TerrainError(what, f"expected an 8- or 16-bit image, got {img.dtype}")
    if not z_max > z_min:
        raise TerrainError(f"{v.key('z_max')} {z_max}", f"expected z_max > z_min ({z_min})")
    # uint8 or uint16 (checked above); cv2's stubs type an image's dtype as integer | floating
    p_max = float(np.iinfo(img.dtype).max)  # type: ignore[type-var]
    return z_min + img.astype(np.float64) * ((z_max - z_min) / p_max)


def ground_level(hm: HeightMap, x: float, y: float) -> float:
    """[m] the ground a standing robot centred on (x, y) has: the median height under its trunk
    centre and its four nominal feet (clamped onto the map)."""
    pts = np.array(((0.0, 0.0), *v.NOMINAL_FEET)) + (x, y)
    return float(np.median(hm.height(pts[:, 0], pts[:, 1])))


def derive_hole_below(hm: HeightMap, depth: float) -> float | None:
    """The hole threshold [m] that follows from the map when ``hole_below`` is not given.

    Rule: ground more than ``depth`` below both the start's and the goal's ground level
    (:func:`ground_level`) is a hole: no foothold of a course that starts and ends on its
    walking surfaces lies that far below both (a course down stairs ends at their bottom, one
    up them starts there). The threshold is put in the middle of the empty height band around
    ``min(start, goal level) - depth``: halfway between the highest cell below it and the lowest
    cell above, so that a foot touching the rim's slope or sinking a little is classed as it
    would be on the nodes. ``None`` (no holes) when no cell lies that deep: steps, stairs, ramps
    and rough ground within ``depth`` of their ends have none.
    """
    sx, sy = hm.start
    cut = min(ground_level(hm, sx, sy), ground_level(hm, hm.goal_x, sy)) - depth
    z = hm.z.ravel()
    below, above = z[z < cut], z[z >= cut]
    if below.size == 0:
        return None
    return float((below.max() + above.min()) / 2) if above.size else cut


def _hole_key(value: Any) -> float | str | None:
    """``hole_below``: a height [m], null (derive from the map) or "none" (no holes)."""
    if isinstance(value, str) and value.strip().lower() == "none":
        return "none"
    if value is None:
        return None
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise TerrainError(f"{v.key('hole_below')} {value!r}", "expected a height [m], null "
                           "(derived from the map) or none (no holes)")
    return v.number(value, v.key("hole_below"))


def image(cfg: Mapping[str, Any], rng: np.random.Generator,
          explicit_keys: set[str] | None = None) -> HeightMap:
    """Load ``terrain.path`` (with its sidecar) as an unvalidated-start HeightMap."""
    path = resolve_path(cfg.get("path"))
    keys = merge_keys(cfg, read_sidecar(path), explicit_keys)
    res = v.number(keys.get("resolution"), v.key("resolution"), positive=True)
    z_min = v.number(keys.get("z_min"), v.key("z_min"))
    z_max = v.number(keys.get("z_max"), v.key("z_max"))
    forward = v.choice(keys.get("forward", "right"), v.key("forward"), tuple(FORWARD_TURNS))
    origin_at = v.choice(keys.get("origin", "corner"), v.key("origin"), ORIGINS)
    hole = _hole_key(keys.get("hole_below"))
    depth = v.number(keys.get("hole_depth", 0.12), v.key("hole_depth"), positive=True)
    limit = v.count(cfg.get("max_pixels", DEFAULT_MAX_PIXELS), v.key("max_pixels"))
    check_pixels(path, limit)  # before a pixel is decoded
    z = read_heights(path, z_min, z_max)
    z = np.rot90(z, FORWARD_TURNS[forward])  # columns along +x, row 0 = largest y
    v.check_extent(z.shape, res, f"{v.key('path')} '{path}'")
    z = np.flipud(z)  # row 0 = smallest y
    ny, nx = z.shape
    half = ((nx - 1) * res / 2, (ny - 1) * res / 2)
    origin = (0.0, 0.0) if origin_at == "corner" else (-half[0], -half[1])
    raw_start = keys.get("start")
    if raw_start is not None:
        start = v.xy(raw_start, v.key("start"))
    elif origin_at == "corner":
        start = (START_INSET, half[1])
    else:
        start = (0.0, 0.0)
    goal = v.optional_number(keys.get("goal_x"), v.key("goal_x"))
    dist = v.optional_number(keys.get("goal_distance"), v.key("goal_distance"))
    x_max = origin[0] + (nx - 1) * res
    if dist is not None:
        if goal is not None:
            raise TerrainError(f"{v.key('goal_distance')} {dist}", f"expected either goal_x "
                               f"({goal}) or goal_distance, not both (set the other to null)")
        if dist <= 0:
            raise TerrainError(f"{v.key('goal_distance')} {dist}", "expected a positive "
                               "distance [m] ahead of the start")
        goal = start[0] + dist
        if goal > x_max + 1e-9:
            raise TerrainError(f"{v.key('goal_distance')} {dist}", f"expected a goal on the map:"
                               f" start x {start[0]:.3f} + {dist} = {goal:.3f} m is past its "
                               f"far edge x {x_max:.3f} m (forward: {forward})")
    if goal is None:
        goal = x_max - START_INSET
    hm = HeightMap(z=z, resolution=res, origin=origin, start=start, goal_x=goal,
                   hole_below=None, name=f"image:{path.name}")
    if hole is None:
        hole = derive_hole_below(hm, depth)
    return replace(hm, hole_below=None if isinstance(hole, str) else hole)  # str: "none"
