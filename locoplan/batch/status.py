"""How a sweep's attempt at a trial ended (:class:`Status`): the strings trials.csv, report.csv
and report.md carry in ``status``.

A :class:`enum.StrEnum`: a member is the string itself (``Status.OK == "ok"``; ``str``,
f-strings, JSON and CSV all give ``"ok"``), so records read back from disk (plain strings)
compare equal to the members and every file keeps its bytes. A record the engine makes itself
(no trial result) has the same string as its ``reason`` (``error``, ``crashed``, ``timeout``);
the reasons a trial ends with are the trial's own (locoplan/experiment/status.py).
"""

from __future__ import annotations

from enum import StrEnum


class Status(StrEnum):
    """A sweep record's ``status`` (locoplan/batch/executors.py's table)."""

    OK = "ok"  # the trial function returned a record (its own reason)
    ERROR = "error"  # the trial function raised
    CRASHED = "crashed"  # the worker died by a signal or exited without a result
    TIMEOUT = "timeout"  # the worker ran past --timeout and was killed
    INTERRUPTED = "interrupted"  # stopped with the sweep (Ctrl-C, SIGTERM): not recorded


WALL_TIMEOUT = "wall_timeout"
"""The report's outcome of a record with status timeout (killed past ``--timeout``), told apart
from a trial's own ``timeout`` reason (e.g. its simulated time limit)."""
