"""The CMA-ES planners' numbers (config group ``planner`` of the coupled and decoupled planners,
configs/planner/coupled*.yaml, decoupled*.yaml) as one frozen, checked object:
:class:`CoupledParams`, built once at the edge (planning/factory.py, which the scenario runs
before anything is written) and passed to :class:`~locoplan.planning.coupled.CoupledPlanner`
and its decoupled subclass, not the config (issue 11).

Every value is checked where it is built: a one-line ConfigError naming ``planner.<key>`` and
what was expected (a horizon of 0, a negative margin, a box whose low end is not below its high
end, a rule the planner does not have, a NaN weight, a key the group does not have, ...).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from types import MappingProxyType
from typing import TYPE_CHECKING, Any

from locoplan.errors import ConfigError
from locoplan.planning.variables import Boxes

if TYPE_CHECKING:
    from collections.abc import Mapping

    from locoplan.planning.optimizer import CMASettings

FOOTHOLD_RULES = ("command", "neutral", "paper")
"""planner.foothold_rule values (see :class:`~locoplan.planning.horizon.HorizonModel`)."""

FOOTHOLD_FRAMES = ("reference", "com")
"""planner.foothold_frame: what the foothold shifts df are relative to. 'com': each candidate's
own rule point (paper.md section 3: a change of timing or CoP moves every later foothold);
'reference': the rule points of the initial guess's CoM, fixed for the replan, the candidate's
own rule point bounding the foothold softly (cost term 'region')."""

COP_VARIABLES = ("shift", "dcm")
"""planner.cop_variables: the CoP entries are the shifts dp (paper) or the phase-end DCM's
offsets from a reference (dp solved in closed form)."""

SIGMA_GROUPS = ("duration", "cop", "foothold")
"""planner.cma.sigma_groups: the variable groups whose sigma0 multipliers are given."""

KEYS = ("name", "horizon", "free_durations", "timing", "cadence", "energy_axes", "stability_margin",
        "stability_samples", "bounds", "foothold_rule", "foothold_frame", "lateral_from_path",
        "foothold_search_step", "swing_speed_max", "leg_clearance", "pendulum_length",
        "terrain_threshold", "terrain_gain", "warm_start", "cop_variables", "free_start_cop",
        "weights", "cma", "hole_region")
"""The keys of the group (configs/planner/coupled.yaml's comments say what each is)."""

BOUNDS = ("swing_T", "stance_T", "cop_shift", "foothold")
CMA = ("popsize", "sigma0", "sigma_groups", "max_iter", "patience", "tol_rel", "diagonal")


@dataclass(frozen=True)
class CoupledParams:
    """configs/planner/coupled.yaml's values (see each key's comment there), checked."""

    name: str  # coupled, decoupled, decoupled_v1 (the factory checks it)
    horizon: int  # >= 1 phases planned ahead
    free_durations: bool  # CMA-ES optimizes the phase durations
    timing: tuple[float, float] | None  # [s] (swing, stance) > 0 each; None: the gait's
    cadence: tuple[float, ...]  # > 0 each: the nominal timing's scales the initial guess tries
    energy_axes: tuple[float, float]  # >= 0 each, weights of the x and y CoM accelerations
    stability_margin: float  # [m] >= 0
    stability_samples: int  # >= 2 CoP samples per phase (its two ends and any between)
    bounds: Boxes  # swing_T, stance_T: 0 < min < max [s]; cop_shift, foothold: (x, y) > 0 [m]
    foothold_rule: str  # one of FOOTHOLD_RULES
    foothold_frame: str  # one of FOOTHOLD_FRAMES
    lateral_from_path: bool
    foothold_search_step: float  # [m] > 0
    swing_speed_max: float  # [m/s] > 0
    leg_clearance: float  # [m] >= 0
    pendulum_length: tuple[float, float]  # [m] 0 < min < max
    terrain_threshold: float  # >= 0, a cost-map value
    terrain_gain: float  # >= 0
    warm_start: bool
    cop_variables: str  # one of COP_VARIABLES
    free_start_cop: bool
    weights: Mapping[str, float]  # cost term (costs.TERMS) -> weight >= 0; absent: 0
    cma: CMASettings  # popsize >= 2, sigma0 > 0, max_iter >= 0, patience >= 1, tol_rel >= 0
    sigma_groups: Mapping[str, float]  # SIGMA_GROUPS -> multiplier of sigma0 > 0 (cma.*)
    # [m] (x, y) sizes > 0 of the region searched for a swing whose foothold region holds no
    # solid cell (a gap's middle); None: never (absent in the config is None)
    hole_region: tuple[float, float] | None = None

    @classmethod
    def from_config(cls, pc: Any) -> CoupledParams:
        """From a ``planner`` block; a one-line ConfigError naming the key for a value no plan
        can be made with or a key the block (or its bounds, timing, cma or cma.sigma_groups)
        does not have. ``timing`` absent is null; a cost term absent from ``weights`` weighs
        0; every other key must be given."""
        from locoplan.planning.costs import TERMS
        from locoplan.planning.optimizer import CMASettings

        k = PlannerKeys(pc)
        k.known("", KEYS)
        name = pc.get("name")
        if not isinstance(name, str):
            raise ConfigError(f"planner.name {name!r}", "expected a string (coupled)")
        timing = None
        if pc.get("timing") is not None:
            k.known("timing", ("swing", "stance"), mapping=" {swing, stance} [s] or null")
            timing = (k.positive("timing.swing", " [s]"), k.positive("timing.stance", " [s]"))
        k.known("bounds", BOUNDS)
        boxes = Boxes(swing_T=k.range("bounds.swing_T", " [s]"),
                      stance_T=k.range("bounds.stance_T", " [s]"),
                      cop_shift=k.pair("bounds.cop_shift", " [m] (x, y half-widths)"),
                      foothold=k.pair("bounds.foothold", " [m] (x, y sizes)"))
        weights = k.mapping("weights", TERMS, "expected a cost term, one of")
        k.known("cma", CMA)
        sigma_groups = k.mapping("cma.sigma_groups", SIGMA_GROUPS,
                                 "expected a variable group, one of", positive=True)
        missing = [g for g in SIGMA_GROUPS if g not in sigma_groups]
        if missing:
            raise ConfigError(f"planner.cma.sigma_groups.{missing[0]}",
                              "missing: expected a positive multiplier of sigma0")
        settings = CMASettings(popsize=k.whole("cma.popsize", 2, " of candidates"),
                               sigma0=k.positive("cma.sigma0", " [scaled units]"),
                               max_iter=k.whole("cma.max_iter", 0, " of generations"),
                               patience=k.whole("cma.patience", 1, " of generations"),
                               tol_rel=k.non_negative("cma.tol_rel"),
                               diagonal=k.flag("cma.diagonal"))
        return cls(
            name=name, horizon=k.whole("horizon", 1, " of phases"),
            free_durations=k.flag("free_durations"), timing=timing,
            cadence=k.positives("cadence", " (scales of the nominal phase durations)"),
            energy_axes=k.pair("energy_axes", " (x, y weights)", positive=False),
            stability_margin=k.non_negative("stability_margin", " [m]"),
            stability_samples=k.whole("stability_samples", 2, " of CoP samples per phase"),
            bounds=boxes, foothold_rule=k.choice("foothold_rule", FOOTHOLD_RULES),
            foothold_frame=k.choice("foothold_frame", FOOTHOLD_FRAMES),
            lateral_from_path=k.flag("lateral_from_path"),
            foothold_search_step=k.positive("foothold_search_step", " [m]"),
            swing_speed_max=k.positive("swing_speed_max", " [m/s]"),
            leg_clearance=k.non_negative("leg_clearance", " [m]"),
            pendulum_length=k.range("pendulum_length", " [m]"),
            terrain_threshold=k.non_negative("terrain_threshold"),
            terrain_gain=k.non_negative("terrain_gain"),
            warm_start=k.flag("warm_start"),
            cop_variables=k.choice("cop_variables", COP_VARIABLES),
            free_start_cop=k.flag("free_start_cop"),
            weights=weights, cma=settings, sigma_groups=sigma_groups,
            hole_region=(None if pc.get("hole_region") is None
                         else k.pair("hole_region", " [m] (x, y sizes) or null")),
        )


def _is_number(v: Any) -> bool:
    return not isinstance(v, bool) and isinstance(v, (int, float)) and math.isfinite(v)


class PlannerKeys:
    """The planner block's values, each checked; the errors name ``planner.<key>`` (every
    planner's params read their block through it: this module's, planning/nominal.py's)."""

    def __init__(self, pc: Any) -> None:
        self.pc = pc

    def get(self, key: str) -> Any:
        from omegaconf import OmegaConf

        return OmegaConf.select(self.pc, key)

    def known(self, key: str, names: tuple[str, ...], mapping: str = "") -> None:
        """The block at ``key`` ('' the group itself) is a mapping of these names only."""
        from omegaconf import DictConfig

        block = self.pc if not key else self.get(key)
        prefix = f"planner.{key}." if key else "planner."
        if not isinstance(block, (DictConfig, dict)):
            raise ConfigError(f"{prefix[:-1]} {block!r}",
                              f"expected a mapping{mapping or ' of ' + ', '.join(names)}")
        unknown = sorted(str(n) for n in set(block) - set(names))
        if unknown:
            raise ConfigError(f"{prefix}{unknown[0]}", f"unknown key; known: {', '.join(names)}")

    def number(self, key: str) -> float:
        v = self.get(key)
        if not _is_number(v):
            raise ConfigError(f"planner.{key}", f"expected a finite number, got {v!r}")
        return float(v)

    def positive(self, key: str, unit: str = "") -> float:
        v = self.number(key)
        if v <= 0:
            raise ConfigError(f"planner.{key} {v:g}", f"expected a positive number{unit}")
        return v

    def non_negative(self, key: str, unit: str = "") -> float:
        v = self.number(key)
        if v < 0:
            raise ConfigError(f"planner.{key} {v:g}", f"expected a number >= 0{unit}")
        return v

    def whole(self, key: str, least: int, what: str = "") -> int:
        v = self.get(key)
        if isinstance(v, bool) or not isinstance(v, int) or v < least:
            raise ConfigError(f"planner.{key} {v!r}", f"expected a whole number{what} >= {least}")
        return v

    def flag(self, key: str) -> bool:
        v = self.get(key)
        if not isinstance(v, bool):
            raise ConfigError(f"planner.{key} {v!r}", "expected true or false")
        return v

    def choice(self, key: str, allowed: tuple[str, ...]) -> str:
        v = self.get(key)
        if not isinstance(v, str) or v not in allowed:
            raise ConfigError(f"planner.{key} {v!r}", f"expected one of {', '.join(allowed)}")
        return v

    def _two(self, key: str) -> tuple[Any, list | None]:
        v = self.get(key)
        listed = _as_list(v)
        return v, listed if listed is not None and len(listed) == 2 else None

    def pair(self, key: str, what: str, positive: bool = True) -> tuple[float, float]:
        """Two numbers, > 0 each (``positive``) or >= 0."""
        v, two = self._two(key)
        if two is None or not all(_is_number(x) and (x > 0 if positive else x >= 0)
                                  for x in two):
            raise ConfigError(f"planner.{key} {v if two is None else two!r}",
                              f"expected a list of 2 numbers {'> 0' if positive else '>= 0'}"
                              f"{what}")
        return (float(two[0]), float(two[1]))

    def positives(self, key: str, what: str) -> tuple[float, ...]:
        """A non-empty list of numbers > 0."""
        v = self.get(key)
        listed = _as_list(v)
        if not listed or not all(_is_number(x) and x > 0 for x in listed):
            raise ConfigError(f"planner.{key} {v!r}",
                              f"expected a non-empty list of numbers > 0{what}")
        return tuple(float(x) for x in listed)

    def range(self, key: str, unit: str) -> tuple[float, float]:
        """[min, max]: two numbers, 0 < min < max."""
        v, two = self._two(key)
        if two is None or not all(_is_number(x) for x in two) or not 0 < two[0] < two[1]:
            raise ConfigError(f"planner.{key} {v if two is None else two!r}",
                              f"expected [min, max]{unit}, two numbers with 0 < min < max")
        return (float(two[0]), float(two[1]))

    def mapping(self, key: str, names: tuple[str, ...], unknown: str,
                positive: bool = False) -> Mapping[str, float]:
        """A mapping of some of ``names`` to numbers (> 0 if ``positive``, else >= 0), in the
        block's order."""
        from omegaconf import DictConfig

        block = self.get(key)
        if not isinstance(block, (DictConfig, dict)):
            raise ConfigError(f"planner.{key} {block!r}",
                              f"expected a mapping of {', '.join(names)} to numbers")
        out: dict[str, float] = {}
        for n in map(str, block):
            if n not in names:
                raise ConfigError(f"planner.{key}.{n}", f"{unknown} {', '.join(names)}")
            out[n] = (self.positive if positive else self.non_negative)(f"{key}.{n}")
        return MappingProxyType(out)


def _as_list(v: Any) -> list | None:
    from omegaconf import ListConfig

    if isinstance(v, (ListConfig, list, tuple)):
        return list(v)
    return None
