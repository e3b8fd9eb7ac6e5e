"""Where the packaged data lives, for an installed wheel and for a source checkout alike."""

from __future__ import annotations

from pathlib import Path

PACKAGE_DIR = Path(__file__).resolve().parent


def _first_existing(*candidates: Path) -> Path:
    for c in candidates:
        if c.is_dir():
            return c
    return candidates[0]


def configs_dir() -> Path:
    """The Hydra config directory: ``locoplan/configs`` in a wheel, ``configs/`` in a checkout."""
    return _first_existing(PACKAGE_DIR / "configs", PACKAGE_DIR.parent / "configs")


def terrains_dir() -> Path:
    """The example terrain images: ``locoplan/terrains`` in a wheel, ``terrains/`` in a checkout."""
    return _first_existing(PACKAGE_DIR / "terrains", PACKAGE_DIR.parent / "terrains")


def robot_xml(name: str) -> Path:
    """The MJCF of a robot shipped with locoplan (``locoplan/robot/<name>.xml``)."""
    return PACKAGE_DIR / "robot" / f"{name}.xml"
