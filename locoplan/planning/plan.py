"""What a planner receives (PlanState) and returns (PhasePlan).

Everything is in world coordinates [m], horizontal vectors are (x, y). The CoM follows the
cart-table closed form within each phase (planning/cart_table.py).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from locoplan.planning import cart_table


@dataclass(frozen=True)
class PlanState:
    """The state a plan starts from (paper: s0 = [x, xdot, p, F]).

    t [s]; com, com_vel: horizontal CoM [m], [m/s]; cop: horizontal CoP [m]; feet: leg -> world
    foot position (3,) [m] (stance feet, and the planned touch-down of a foot in swing);
    phase: index of the next phase in the gait's periodic schedule; yaw [rad]: heading;
    lateral_ref [m]: y of the commanded straight path (the start y).
    """

    t: float
    com: NDArray
    com_vel: NDArray
    cop: NDArray
    feet: dict[str, NDArray]
    phase: int
    yaw: float = 0.0
    lateral_ref: float = 0.0


@dataclass(frozen=True)
class Phase:
    """One planned phase: its timing, CoP law, pendulum and (for a swing) the foothold."""

    index: int                  # phase index in the gait's periodic schedule
    swing_leg: str | None       # leg in swing, None for a four-leg stance
    t_start: float              # [s] absolute start time
    duration: float             # [s]
    com0: NDArray               # (2,) [m] CoM at the phase start
    vel0: NDArray               # (2,) [m/s] CoM velocity at the phase start
    cop0: NDArray               # (2,) [m] CoP at the phase start
    cop_shift: NDArray          # (2,) [m] CoP displacement over the phase (delta p)
    height: float               # [m] pendulum length h (CoM above the support plane)
    foothold: NDArray | None    # (3,) [m] swing-foot touch-down target, None for stance
    stance: dict[str, NDArray]  # leg -> (3,) world position of each foot in support

    @property
    def t_end(self) -> float:
        return self.t_start + self.duration

    @property
    def omega(self) -> float:
        return float(cart_table.omega(self.height))

    def com_state(self, t: float) -> tuple[NDArray, NDArray, NDArray]:
        """CoM position [m], velocity [m/s], acceleration [m/s^2] at absolute time t."""
        tau = min(max(t - self.t_start, 0.0), self.duration)
        x, v, a = cart_table.state(
            tau, self.com0, self.vel0, self.cop0, self.cop_shift, self.duration, self.omega
        )
        return x, v, a

    def cop(self, t: float) -> NDArray:
        """CoP [m] at absolute time t."""
        s = 0.0 if self.duration <= 0 else min(max((t - self.t_start) / self.duration, 0.0), 1.0)
        return self.cop0 + s * self.cop_shift

    def end(self) -> tuple[NDArray, NDArray, NDArray]:
        """CoM position, velocity and CoP at the phase end."""
        x, v, _ = self.com_state(self.t_end)
        return x, v, self.cop0 + self.cop_shift


@dataclass(frozen=True)
class PhasePlan:
    """A horizon of phases; the trial executes the first and replans at its end."""

    phases: tuple[Phase, ...]
    planning_ms: float = 0.0
    cost: float = float("nan")
    info: dict = field(default_factory=dict)

    @property
    def current(self) -> Phase:
        return self.phases[0]

    def next_state(self, feet_after: dict[str, NDArray] | None = None) -> PlanState:
        """The state at the end of the first phase if it is executed as planned."""
        ph = self.current
        x, v, p = ph.end()
        feet = dict(ph.stance)
        if ph.swing_leg is not None and ph.foothold is not None:
            feet[ph.swing_leg] = np.asarray(ph.foothold, dtype=float)
        if feet_after:
            feet.update(feet_after)
        return PlanState(t=ph.t_end, com=x, com_vel=v, cop=p, feet=feet, phase=ph.index + 1)
