"""Errors that reach the user as one line and exit code 2.

Every error carries the offending input (``what``) and what was expected, so that the CLI can
print ``error: <what>: <message>`` without a traceback.
"""

from __future__ import annotations


class LocoplanError(Exception):
    """Bad input: a config value, a file, a terrain. The CLI prints it and exits with code 2."""

    exit_code = 2

    def __init__(self, what: str, message: str) -> None:
        self.what = what
        self.message = message
        super().__init__(f"{what}: {message}")


class ConfigError(LocoplanError):
    """An unknown config key or group, or a malformed value."""


class TerrainError(LocoplanError):
    """A heightmap or terrain that cannot be used (missing file, NaN heights, bad resolution...)."""


class WriteError(LocoplanError):
    """A result file that could not be written (a full disk, a read-only folder): ``what`` is
    the file's path; nothing half-written is left (locoplan.outdir writes atomically)."""


class Interrupted(KeyboardInterrupt):
    """SIGTERM or SIGHUP (what ``timeout``, ``kill`` and a closed terminal send) raised as a
    KeyboardInterrupt, so that it unwinds like Ctrl-C: ``finally`` blocks remove half-written
    folders and the command prints one line. ``exit_code``: 128 + the signal's number (the
    shell's convention: 143 for SIGTERM)."""

    def __init__(self, signum: int) -> None:
        import signal

        self.signum = int(signum)
        self.name = signal.Signals(self.signum).name
        self.exit_code = 128 + self.signum
        super().__init__(self.name)


def raise_on_termination() -> None:
    """Have SIGTERM and SIGHUP raise :class:`Interrupted` in the main thread (the CLI's
    entry point calls this; a signal the parent set to be ignored, e.g. nohup's SIGHUP, stays
    ignored)."""
    import signal

    def handler(signum, frame):
        raise Interrupted(signum)

    for sig in (signal.SIGTERM, signal.SIGHUP):
        if signal.getsignal(sig) is not signal.SIG_IGN:
            signal.signal(sig, handler)


def interrupt_exit_code(exc: KeyboardInterrupt) -> int:
    """128 + the signal's number: 130 for Ctrl-C (SIGINT), 143 for SIGTERM."""
    return getattr(exc, "exit_code", 130)
