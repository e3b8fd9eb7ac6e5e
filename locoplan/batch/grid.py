"""Expand Hydra-style sweep overrides into a grid of trial points, and read sweep presets.

``planner=coupled,decoupled terrain.gap_width=0.10,0.20`` is a 2 x 2 grid; every point runs with
seeds 0..K-1. Parsing uses Hydra's own override parser, so quoting (``key='a,b'``), ``choice(...)``
and ``range(start, stop[, step])`` behave exactly as in ``hydra --multirun``.
"""

from __future__ import annotations

import itertools
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

from locoplan.config import check_override_syntax
from locoplan.errors import ConfigError

SEED_KEY = "seed"


@dataclass(frozen=True)
class GridPoint:
    """One point of the grid (without its seed).

    ``overrides``: the Hydra overrides that compose this point, in command-line order.
    ``values``: swept key -> value at this point (e.g. ``{"planner": "coupled", "terrain.gap_width":
    0.1}``); numbers keep their type.
    """

    overrides: tuple[str, ...]
    values: tuple[tuple[str, Any], ...]

    def as_dict(self) -> dict[str, Any]:
        return dict(self.values)


@dataclass(frozen=True)
class Grid:
    """A sweep's grid: constant overrides, swept keys with their values, and all points."""

    overrides: tuple[str, ...]
    base_overrides: tuple[str, ...]
    swept: tuple[tuple[str, tuple[Any, ...]], ...]
    points: tuple[GridPoint, ...]

    @property
    def swept_keys(self) -> tuple[str, ...]:
        return tuple(k for k, _ in self.swept)


@dataclass(frozen=True)
class Preset:
    """A named sweep from ``configs/sweep/<name>.yaml``: overrides and a default seed count."""

    name: str
    overrides: tuple[str, ...]
    seeds: int
    description: str = ""


def _plain(value: Any) -> Any:
    """Hydra's parsed value as a plain Python value (quoted strings lose their quotes)."""
    text = getattr(value, "text", None)
    return text if isinstance(text, str) else value


def expand_grid(overrides: Sequence[str]) -> Grid:
    """Parse overrides and expand comma/choice/range sweeps into the cartesian product.

    Raises :class:`ConfigError` on a malformed override, an interval or glob sweep (which have no
    finite list of values), a swept key given twice, or a ``seed`` override (seeds come from
    ``--seeds``).
    """
    from hydra.core.override_parser.overrides_parser import OverridesParser
    from hydra.core.override_parser.types import ValueType
    from hydra.errors import HydraException

    overrides = [str(o) for o in overrides]
    check_override_syntax(overrides)  # names the override, with a hint to quote odd values
    try:
        parsed = OverridesParser.create().parse_overrides(overrides)
    except HydraException as exc:
        raise ConfigError("overrides " + " ".join(overrides), " ".join(str(exc).split())) from None

    axes: list[list[tuple[str, Any]]] = []
    swept: list[tuple[str, tuple[Any, ...]]] = []
    base: list[str] = []
    seen: set[str] = set()
    for text, ov in zip(overrides, parsed, strict=True):
        key = ov.key_or_group
        if key == SEED_KEY:
            raise ConfigError(f"override '{text}'", "the seed is set by --seeds (seeds 0..K-1)")
        if key in seen:
            raise ConfigError(f"override '{text}'", f"'{key}' is given more than once")
        seen.add(key)
        if not ov.is_sweep_override():
            base.append(text)
            axes.append([(text, None)])
            continue
        if ov.value_type in (ValueType.INTERVAL_SWEEP, ValueType.GLOB_CHOICE_SWEEP):
            raise ConfigError(f"override '{text}'", "interval and glob sweeps have no finite list "
                              "of values; list the values (a,b,c) or use range(start,stop,step)")
        strings = list(ov.sweep_string_iterator())
        values = [_plain(v) for v in ov.sweep_iterator()]
        if not strings:
            raise ConfigError(f"override '{text}'", "the sweep has no values")
        lhs = ov.get_key_element()
        axes.append([(f"{lhs}={s}", v) for s, v in zip(strings, values, strict=True)])
        swept.append((key, tuple(values)))

    swept_keys = {k for k, _ in swept}
    points = []
    for combo in itertools.product(*axes):
        ovs = tuple(o for o, _ in combo)
        vals = tuple(
            (ov.key_or_group, v) for (_, v), ov in zip(combo, parsed, strict=True)
            if ov.key_or_group in swept_keys
        )
        points.append(GridPoint(overrides=ovs, values=vals))
    return Grid(tuple(overrides), tuple(base), tuple(swept), tuple(points))


def seed_override(seed: int) -> str:
    """The override that sets a trial's seed."""
    return f"{SEED_KEY}={int(seed)}"


def load_preset(name: str) -> Preset:
    """Read ``sweep/<name>.yaml`` from the config folders (keys: ``overrides`` list, ``seeds``
    int, ``description``); the first folder that has it wins, as for every config.

    Raises :class:`ConfigError` naming the known presets when ``name`` is not one of them.
    """
    import yaml

    from locoplan.paths import config_dirs

    folders = [d / "sweep" for d in config_dirs() if (d / "sweep").is_dir()]
    known = sorted({p.stem for f in folders for p in f.glob("*.yaml")})
    if name not in known:
        raise ConfigError(f"--preset {name}", f"unknown preset; known: {', '.join(known) or '-'}")
    path = next(f / f"{name}.yaml" for f in folders if (f / f"{name}.yaml").is_file())
    data = yaml.safe_load(path.read_text()) or {}
    ovs = data.get("overrides", [])
    seeds = data.get("seeds", 1)
    if not isinstance(ovs, list) or not all(isinstance(o, str) for o in ovs):
        raise ConfigError(str(path), "'overrides' must be a list of strings like 'planner=a,b'")
    if not isinstance(seeds, int) or seeds < 1:
        raise ConfigError(str(path), f"'seeds' must be a positive integer, got {seeds!r}")
    return Preset(name, tuple(ovs), seeds, str(data.get("description", "")))


def merge_overrides(preset: Sequence[str], extra: Sequence[str]) -> list[str]:
    """Preset overrides with command-line ones appended; a command-line key replaces the
    preset's."""
    def key(o: str) -> str:
        return o.split("=", 1)[0].lstrip("+~")

    extra_keys = {key(o) for o in extra}
    return [o for o in preset if key(o) not in extra_keys] + list(extra)
