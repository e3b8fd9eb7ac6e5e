"""Decision variables of a horizon (paper.md section 3), their boxes and their [0, 10] scaling.

Per phase, in this order: the duration T [s], the CoP shift dp = (dp_x, dp_y) [m] (horizontal
frame) and, for a swing phase, the foothold shift df = (df_x, df_y) [m] (horizontal frame). One
cycle of the crawl is 2 * 3 + 4 * 5 = 26 numbers.

A :class:`Layout` maps a full parameter vector u (physical units) to and from the vector z that
CMA-ES sees: only the *free* entries of u, each scaled so that its box maps onto [0, 10]
(paper.md section 6). The decoupled planner fixes T and df and frees dp only.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from locoplan.planning.gait import Gait

SCALE = 10.0  # each box maps onto [0, SCALE] (paper.md section 6)


@dataclass(frozen=True)
class Boxes:
    """Bounds of the decision variables.

    swing_T, stance_T: (min, max) phase durations [s]; cop_shift: (x, y) half-widths [m] of the
    CoP-shift box; foothold: (x, y) full sizes [m] of the foothold region, centred on the
    nominal foothold.
    """

    swing_T: tuple[float, float]
    stance_T: tuple[float, float]
    cop_shift: tuple[float, float]
    foothold: tuple[float, float]


@dataclass(frozen=True, eq=False)
class Layout:
    """Where each phase's parameters sit in u, their boxes, and which entries are free.

    phase_index: (H,) gait phase indices; swing_leg: per phase, the swinging leg or None;
    t_idx: (H,) index of T in u; dp_idx: (H, 2); df_idx: (H, 2), -1 for stance phases;
    lo, hi: (n,) box [physical units]; free: (n,) bool; nominal: (n,) the nominal u (nominal
    durations, no CoP or foothold shift); cop0_idx: (2,) index of a shift [m] of the CoP at the
    horizon start (the robot standing still may place it anywhere), or None (CoP continuous);
    cadence: the scale of the gait's durations the nominal ones are (before their boxes).
    """

    phase_index: tuple[int, ...]
    swing_leg: tuple[str | None, ...]
    t_idx: NDArray
    dp_idx: NDArray
    df_idx: NDArray
    lo: NDArray
    hi: NDArray
    free: NDArray
    nominal: NDArray
    cop0_idx: NDArray | None = None
    cadence: float = 1.0

    @property
    def n(self) -> int:
        """Length of the full vector u."""
        return len(self.lo)

    @property
    def n_free(self) -> int:
        """Number of variables CMA-ES optimizes."""
        return int(self.free.sum())

    @property
    def horizon(self) -> int:
        return len(self.phase_index)

    def scale(self, u: NDArray) -> NDArray:
        """Free entries of u (..., n) -> z (..., n_free) in [0, 10] over the boxes."""
        u = np.asarray(u, dtype=float)[..., self.free]
        lo, hi = self.lo[self.free], self.hi[self.free]
        return (u - lo) / (hi - lo) * SCALE

    def unscale(self, z: NDArray, fixed: NDArray | None = None) -> tuple[NDArray, NDArray]:
        """z (P, n_free) -> (u (P, n) clipped into the boxes, out-of-box distance (P,) [z units]).

        Fixed entries take ``fixed`` (n,) (default: the nominal vector).
        """
        z = np.atleast_2d(np.asarray(z, dtype=float))
        zc = np.clip(z, 0.0, SCALE)
        excess = np.abs(z - zc).sum(axis=1)
        u = np.repeat((self.nominal if fixed is None else fixed)[None, :], len(z), axis=0)
        lo, hi = self.lo[self.free], self.hi[self.free]
        u[:, self.free] = lo + zc / SCALE * (hi - lo)
        return u, excess

    def split(self, u: NDArray) -> tuple[NDArray, NDArray, NDArray]:
        """u (P, n) -> T (P, H) [s], dp (P, H, 2) [m], df (P, H, 2) [m] (zero for stance)."""
        u = np.atleast_2d(u)
        T = u[:, self.t_idx]
        dp = u[:, self.dp_idx]
        df = np.where(self.df_idx[None] >= 0, u[:, np.maximum(self.df_idx, 0)], 0.0)
        return T, dp, df


def make_layout(gait: Gait, first_phase: int, horizon: int, boxes: Boxes,
                free_T: bool = True, free_dp: bool = True, free_df: bool = True,
                free_cop0: bool = False, cadence: float = 1.0) -> Layout:
    """The layout of ``horizon`` phases of ``gait`` starting at phase index ``first_phase``.

    The CoP-shift box is centred on zero, the foothold box on the nominal foothold (df = 0),
    the duration boxes are ``boxes.swing_T`` / ``boxes.stance_T``. free_cop0 appends two
    variables: the shift of the horizon's initial CoP from the state's (CoP-shift box).
    cadence: the nominal durations are the gait's times this (then clipped to their boxes).
    """
    lo, hi, nom, free = [], [], [], []
    t_idx, dp_idx, df_idx, legs, idx = [], [], [], [], []

    def add(a: float, b: float, n0: float, f: bool) -> int:
        lo.append(a)
        hi.append(b)
        nom.append(n0)
        free.append(f)
        return len(lo) - 1

    for i in range(horizon):
        k = first_phase + i
        leg = gait.swing_leg(k)
        T_lo, T_hi = boxes.swing_T if leg else boxes.stance_T
        T_nom = float(np.clip(gait.nominal_duration(k) * cadence, T_lo, T_hi))
        t_idx.append(add(T_lo, T_hi, T_nom, free_T))
        dp_idx.append([add(-c, c, 0.0, free_dp) for c in boxes.cop_shift])
        if leg:
            df_idx.append([add(-s / 2, s / 2, 0.0, free_df) for s in boxes.foothold])
        else:
            df_idx.append([-1, -1])
        legs.append(leg)
        idx.append(k)
    cop0 = np.array([add(-c, c, 0.0, True) for c in boxes.cop_shift]) if free_cop0 else None
    return Layout(
        phase_index=tuple(idx),
        swing_leg=tuple(legs),
        t_idx=np.array(t_idx),
        dp_idx=np.array(dp_idx),
        df_idx=np.array(df_idx),
        lo=np.array(lo),
        hi=np.array(hi),
        free=np.array(free, dtype=bool),
        nominal=np.array(nom),
        cop0_idx=cop0,
        cadence=float(cadence),
    )
