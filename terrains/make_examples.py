"""Make the example terrain images in this folder (run: ``python terrains/make_examples.py``).

Each image is the terrain seen from above: columns run along +x (walking direction), the top row
is the largest y, pixel (row r, column c) of an H-row image sits at x = c * res,
y = (H - 1 - r) * res. Heights are ``z_min + pixel / pixel_max * (z_max - z_min)``; the sidecar
``<stem>.yaml`` beside each image gives resolution, z range, start, goal and hole threshold.
Deterministic: the same files come out every time.
"""

from __future__ import annotations

from pathlib import Path

import cv2
import numpy as np
import yaml

HERE = Path(__file__).resolve().parent
RES = 0.02  # [m/pixel]


def grid(length: float, width: float) -> tuple[np.ndarray, np.ndarray]:
    """World x, y [m] of every pixel, in world orientation (row 0 = smallest y)."""
    nx, ny = round(length / RES) + 1, round(width / RES) + 1
    return np.meshgrid(np.arange(nx) * RES, np.arange(ny) * RES)


def save(stem: str, z: np.ndarray, dtype: type, z_min: float, z_max: float, **sidecar) -> None:
    """Quantize world-oriented heights ``z`` [m] to ``dtype`` and write ``stem.png`` + yaml."""
    top = np.iinfo(dtype).max
    pix = np.rint((np.clip(z, z_min, z_max) - z_min) / (z_max - z_min) * top).astype(dtype)
    cv2.imwrite(str(HERE / f"{stem}.png"), np.flipud(pix))  # image: top row = largest y
    meta = {"resolution": RES, "z_min": z_min, "z_max": z_max, **sidecar}
    (HERE / f"{stem}.yaml").write_text(yaml.safe_dump(meta, sort_keys=False))


def stones(rng: np.random.Generator) -> None:
    """16-bit stepping stones: two 1.2 x 0.8 m pads, 10 scattered turned stones over a pit."""
    x, y = grid(4.4, 1.6)
    z = np.zeros_like(x)  # pit floor at 0
    pad = 0.24
    for cx in (0.6, 3.8):
        z[(np.abs(x - cx) <= 0.6) & (np.abs(y - 0.8) <= 0.4)] = pad
    for cx in np.linspace(1.4, 2.8, 5):
        for cy in (0.48, 1.12):
            ox, oy, yaw = rng.uniform(-1, 1, 3) * (0.04, 0.04, 0.4)
            u = np.cos(yaw) * (x - cx - ox) + np.sin(yaw) * (y - cy - oy)
            w = -np.sin(yaw) * (x - cx - ox) + np.cos(yaw) * (y - cy - oy)
            z[(np.abs(u) <= 0.12) & (np.abs(w) <= 0.12)] = pad - 0.08 + rng.uniform(-0.02, 0.02)
    save("stones16", z, np.uint16, 0.0, 0.3, start=[0.6, 0.8], goal_x=3.8, hole_below=0.05)


def steps(rng: np.random.Generator) -> None:
    """8-bit steps: up 10 cm, up 10 cm on a skewed edge (higher on the left, +y), then down."""
    x, y = grid(5.0, 1.6)
    z = np.zeros_like(x)
    z += 0.10 * (x >= 1.2)
    z += 0.10 * (x >= 2.0 - 0.25 * (y - 0.8))  # skewed riser: reached earlier at large y
    z -= 0.10 * (x >= 3.4)
    save("steps8", z, np.uint8, 0.0, 0.255, start=[0.6, 0.8], goal_x=4.2, hole_below=None)


def rough(rng: np.random.Generator) -> None:
    """16-bit rough ground: smoothed noise of up to +-8 cm, flat where the robot starts."""
    x, _y = grid(5.0, 2.0)
    noise = cv2.GaussianBlur(rng.normal(size=x.shape), (0, 0), sigmaX=6.0)
    noise *= 0.08 / np.abs(noise).max()
    fade = np.clip((x - 1.2) / 0.6, 0.0, 1.0)  # flat start pad, then rough
    save("rough16", noise * fade, np.uint16, -0.1, 0.1, start=[0.6, 1.0], goal_x=4.2,
         hole_below=None)


def main() -> None:
    rng = np.random.default_rng(2017)
    stones(rng)
    steps(rng)
    rough(rng)


if __name__ == "__main__":
    main()
