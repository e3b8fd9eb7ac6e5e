"""A one-line progress bar on stderr: trials done, successes so far, failures, time left.

On a terminal the line is redrawn in place; otherwise (a log file, CI) a line is printed each time
another tenth of the trials has finished, so logs stay short.
"""

from __future__ import annotations

import sys
import time
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any, TextIO

from locoplan.batch.status import Status

BAR_WIDTH = 24


def _is_tty(stream: Any) -> bool:
    """Whether stream is a terminal (a progress line is then redrawn in place)."""
    return bool(getattr(stream, "isatty", lambda: False)())


def _clock(seconds: float) -> str:
    s = round(max(0.0, seconds))
    h, rem = divmod(s, 3600)
    m, s = divmod(rem, 60)
    return f"{h}:{m:02d}:{s:02d}" if h else f"{m}:{s:02d}"


@dataclass
class Progress:
    """Counts of a running sweep. ``total`` includes the ``resumed`` trials already on disk."""

    total: int
    resumed: int = 0
    resumed_successes: int = 0
    stream: TextIO | None = None
    label: str = "sweep"
    done: int = 0
    successes: int = 0
    failed: int = 0
    started_s: float = field(default_factory=time.monotonic)
    _printed_tenths: int = -1

    def __post_init__(self) -> None:
        if self.stream is None:
            self.stream = sys.stderr

    @property
    def tty(self) -> bool:
        return _is_tty(self.stream)

    def update(self, record: Mapping[str, Any]) -> None:
        """Count one finished trial (its record) and redraw."""
        self.done += 1
        self.successes += bool(record.get("success"))
        self.failed += record.get("status", Status.OK) != Status.OK
        self.draw()

    def seconds_left(self) -> float | None:
        """Estimated time left [s]: mean time per trial run so far times the trials to go."""
        if self.done == 0:
            return None
        todo = self.total - self.resumed - self.done
        return (time.monotonic() - self.started_s) / self.done * todo

    def line(self) -> str:
        n = self.resumed + self.done
        frac = n / self.total if self.total else 1.0
        bar = "#" * round(frac * BAR_WIDTH)
        left = self.seconds_left()
        parts = [
            f"{self.label} [{bar:<{BAR_WIDTH}}] {n}/{self.total} trials",
            f"success {self.resumed_successes + self.successes}/{n}",
        ]
        if self.resumed:
            parts.append(f"{self.resumed} resumed")
        if self.failed:
            parts.append(f"{self.failed} error/crashed/timeout")
        parts.append(f"{_clock(time.monotonic() - self.started_s)} elapsed")
        parts.append(f"~{_clock(left)} left" if left is not None else "time left: -")
        return " | ".join(parts)

    def draw(self) -> None:
        assert self.stream is not None
        if self.tty:
            self.stream.write("\r" + self.line() + "\x1b[K")
            self.stream.flush()
            return
        todo = self.total - self.resumed
        tenths = int(10 * self.done / todo) if todo else 10
        if tenths > self._printed_tenths or self.done == todo:
            self._printed_tenths = tenths
            self.stream.write(self.line() + "\n")
            self.stream.flush()

    def close(self) -> None:
        assert self.stream is not None
        if self.tty:
            self.stream.write("\n")
            self.stream.flush()


MIN_CHECK_POINTS = 10
"""A grid of fewer points is checked without a progress line (it takes about a second); my
choice, not the paper's."""


@dataclass
class CheckProgress:
    """Progress of a sweep's checks before any trial runs (composing and validating every grid
    point: about 0.1 s a point and seed, minutes for a large grid, issue 11). On a terminal the
    line is redrawn in place and erased at the end, so that what follows (an error, the trials'
    bar) stands alone; otherwise a line is printed at each tenth of the points. Grids of fewer
    than :data:`MIN_CHECK_POINTS` points print nothing."""

    total: int
    seeds: int = 1
    stream: TextIO | None = None
    done: int = 0
    _printed_tenths: int = 0

    def __post_init__(self) -> None:
        if self.stream is None:
            self.stream = sys.stderr

    @property
    def shown(self) -> bool:
        return self.total >= MIN_CHECK_POINTS

    @property
    def tty(self) -> bool:
        return _is_tty(self.stream)

    def line(self) -> str:
        seeds = f" x {self.seeds} seeds" if self.seeds > 1 else ""
        return (f"checking the grid before any trial runs: {self.done}/{self.total} points"
                f"{seeds}")

    def update(self) -> None:
        """Count one checked grid point and redraw."""
        self.done += 1
        if not self.shown:
            return
        assert self.stream is not None
        if self.tty:
            self.stream.write("\r" + self.line() + "\x1b[K")
            self.stream.flush()
            return
        tenths = 10 * self.done // self.total
        if tenths > self._printed_tenths:
            self._printed_tenths = tenths
            self.stream.write(self.line() + "\n")
            self.stream.flush()

    def close(self) -> None:
        """Erase the terminal's line (the count is of no use once the checks are over)."""
        assert self.stream is not None
        if self.shown and self.tty and self.done:
            self.stream.write("\r\x1b[K")
            self.stream.flush()
