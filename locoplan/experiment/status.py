"""How a trial ended (:class:`Reason`): the one definition of the strings trial.json,
trials.csv, report.csv and report.md carry in ``reason``. How a sweep's attempt at a trial
ended is the batch engine's (:class:`locoplan.batch.status.Status`).

A :class:`enum.StrEnum`: a member is the string itself (``Reason.FELL == "fell"``, ``str``,
f-strings, JSON and CSV all give ``"fell"``), so records read back from disk (plain strings)
compare equal to the members and every file keeps its bytes.
"""

from __future__ import annotations

from enum import StrEnum

from locoplan.batch.status import Status


class Reason(StrEnum):
    """A record's ``reason``: the trial's own end (experiment/outcome.py, trial.py), or, for an
    attempt that produced no trial result, the sweep's (``error``, ``crashed``, ``timeout``)."""

    REACHED_GOAL = "reached_goal"  # the CoM passed the goal with nothing ending the trial before
    FELL = "fell"
    STEPPED_IN_GAP = "stepped_in_gap"
    TORQUE_LIMIT = "torque_limit"
    JOINT_LIMIT = "joint_limit"
    TIMEOUT = "timeout"  # sim.max_time of simulated time without reaching the goal
    DIVERGED = "diverged"  # the simulation blew up (SimulationDiverged)
    ERROR = "error"  # the trial function raised (sweep)
    CRASHED = "crashed"  # the worker died or exited without a result (sweep)


TRIAL_REASONS = (Reason.REACHED_GOAL, Reason.FELL, Reason.STEPPED_IN_GAP, Reason.TORQUE_LIMIT,
                 Reason.JOINT_LIMIT, Reason.TIMEOUT, Reason.DIVERGED)
"""The reasons a trial itself ends with (a trial.json's ``reason``), in the report's order."""


# the engine's own records (no trial result) carry their status as their reason
assert (Reason.ERROR, Reason.CRASHED, Reason.TIMEOUT) == (Status.ERROR, Status.CRASHED,
                                                          Status.TIMEOUT)
