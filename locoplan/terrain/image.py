"""Terrains from files: a grayscale PNG (8- or 16-bit) or a ``.npy`` of heights in metres.

Orientation: the file is the terrain seen from above. Columns run along +x (the walking
direction), the top row is the largest y, and the world origin (0, 0) is the centre of the
bottom-left pixel; pixel (row r, column c) of an H-row file sits at
``x = c * resolution``, ``y = (H - 1 - r) * resolution``. A ``.npy`` is read the same way (row 0
is the far, largest-y edge), so a PNG and the array ``cv2.imread`` gives of it agree.

Heights: an image pixel p becomes ``z_min + p / p_max * (z_max - z_min)`` with p_max = 255 or
65535 (the file is read unchanged, no colour conversion); a ``.npy`` holds metres (z_min, z_max
unused). Keys may also come from a sidecar ``<stem>.yaml`` beside the file; a key given on the
command line (listed in ``explicit_keys``) beats the sidecar, which beats the config defaults.
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np

from locoplan.errors import TerrainError
from locoplan.paths import terrain_search_dirs
from locoplan.terrain import validate as v
from locoplan.terrain.heightmap import HeightMap

SIDECAR_KEYS = ("resolution", "z_min", "z_max", "start", "goal_x", "hole_below")
START_INSET = 0.6
"""[m] default start: this far from the left edge, centred in y (our choice: half a pallet)."""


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
        data = yaml.safe_load(side.read_text())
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
    p_max = float(np.iinfo(img.dtype).max)
    return z_min + img.astype(np.float64) * ((z_max - z_min) / p_max)


def image(cfg: Mapping[str, Any], rng: np.random.Generator,
          explicit_keys: set[str] | None = None) -> HeightMap:
    """Load ``terrain.path`` (with its sidecar) as an unvalidated-start HeightMap."""
    path = resolve_path(cfg.get("path"))
    keys = merge_keys(cfg, read_sidecar(path), explicit_keys)
    res = v.number(keys.get("resolution"), v.key("resolution"), positive=True)
    z_min = v.number(keys.get("z_min"), v.key("z_min"))
    z_max = v.number(keys.get("z_max"), v.key("z_max"))
    hole = v.optional_number(keys.get("hole_below"), v.key("hole_below"))
    z = read_heights(path, z_min, z_max)
    v.check_extent(z.shape, res, f"{v.key('path')} '{path}'")
    z = np.flipud(z)  # row 0 = smallest y
    ny, nx = z.shape
    raw_start = keys.get("start")
    start = ((START_INSET, (ny - 1) * res / 2) if raw_start is None
             else v.xy(raw_start, v.key("start")))
    goal = v.optional_number(keys.get("goal_x"), v.key("goal_x"))
    if goal is None:
        goal = (nx - 1) * res - START_INSET
    return HeightMap(z=z, resolution=res, origin=(0.0, 0.0), start=start, goal_x=goal,
                     hole_below=hole, name=f"image:{path.name}")
