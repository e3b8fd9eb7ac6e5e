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
