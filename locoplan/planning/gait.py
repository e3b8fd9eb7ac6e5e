"""The crawl gait: a cycle of phases, each a single-leg swing or a four-leg stance.

paper.md section 3: one cycle is [LH, LF, stance, RH, RF, stance] (W15's lateral sequence with
four-leg stance phases where consecutive swing legs are diagonal). The order is a config value.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from locoplan.errors import ConfigError

LEGS: tuple[str, ...] = ("lf", "rf", "lh", "rh")
STANCE = "stance"


@dataclass(frozen=True)
class Gait:
    """A periodic phase schedule and the nominal timing that realizes a velocity command.

    sequence: legs to swing ('lf', 'rf', 'lh', 'rh') or 'stance', one entry per phase.
    velocity [m/s]: forward speed command; swing_duration, stance_duration [s]: nominal phase
    durations; step_height [m]: swing apex clearance above the higher end of the step.
    """

    sequence: tuple[str, ...]
    velocity: float
    swing_duration: float
    stance_duration: float
    step_height: float

    @property
    def n_phases(self) -> int:
        return len(self.sequence)

    def swing_leg(self, k: int) -> str | None:
        """The leg swinging in phase k of the (infinite, periodic) schedule, None for stance."""
        leg = self.sequence[k % self.n_phases]
        return None if leg == STANCE else leg

    def nominal_duration(self, k: int) -> float:
        """Nominal duration [s] of phase k."""
        return self.stance_duration if self.swing_leg(k) is None else self.swing_duration

    @property
    def cycle_duration(self) -> float:
        """[s] one cycle at nominal timing."""
        return sum(self.nominal_duration(k) for k in range(self.n_phases))

    @property
    def step_duration(self) -> float:
        """T_step [s] of the seed's equation 4: the mean phase duration at nominal timing."""
        return self.cycle_duration / self.n_phases

    @property
    def step_length(self) -> float:
        """d_step [m] of the seed's equation 4: CoM travel per phase at the commanded velocity."""
        return self.velocity * self.step_duration


def gait_from_config(cfg) -> Gait:
    """Build a :class:`Gait` from the ``gait`` config group, checking its values."""
    seq = tuple(str(s).lower() for s in cfg.sequence)
    legs = [s for s in seq if s != STANCE]
    bad = [s for s in seq if s != STANCE and s not in LEGS]
    if bad:
        raise ConfigError("gait.sequence", f"expected legs among {LEGS} or 'stance', got {bad}")
    if sorted(legs) != sorted(LEGS):
        raise ConfigError("gait.sequence", f"expected each leg exactly once per cycle, got {seq}")
    for key in ("swing_duration", "stance_duration"):
        if not float(cfg[key]) > 0:
            raise ConfigError(f"gait.{key}", f"expected a duration > 0 s, got {cfg[key]}")
    if not 0 <= float(cfg.velocity) <= 1.0:
        raise ConfigError("gait.velocity", f"expected 0..1 m/s, got {cfg.velocity}")
    if not float(cfg.step_height) > 0 or not math.isfinite(float(cfg.step_height)):
        raise ConfigError("gait.step_height", f"expected a height > 0 m, got {cfg.step_height}")
    return Gait(
        sequence=seq,
        velocity=float(cfg.velocity),
        swing_duration=float(cfg.swing_duration),
        stance_duration=float(cfg.stance_duration),
        step_height=float(cfg.step_height),
    )
