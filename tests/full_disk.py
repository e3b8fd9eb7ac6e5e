"""A full disk, simulated: every file opened for writing under a folder fails to take data.

``install(folder)`` wraps ``open`` (``builtins.open``, ``io.open``, hence ``os.fdopen``,
``Path.write_text``, matplotlib's and NumPy's writers): the file is created, as on a full
filesystem, but its first ``write`` raises ``OSError(ENOSPC)``. Files opened by descriptor
count when the descriptor's path is under the folder. Used in-process by tests and, via
``python -c``, by CLI tests (``run_cli``).
"""

from __future__ import annotations

import builtins
import errno
import io
import os
from pathlib import Path

_real_open = io.open


class _FullFile:
    def __init__(self, f):
        self._f = f

    def write(self, data):
        raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))

    writelines = write

    def __getattr__(self, name):
        return getattr(self._f, name)

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self._f.close()

    def __iter__(self):
        return iter(self._f)


def _path_of(file) -> str:
    if isinstance(file, int):
        try:
            return os.readlink(f"/proc/self/fd/{file}")
        except OSError:
            return ""
    return os.path.abspath(os.fsdecode(file))


def install(folder: str | Path, only: str = "") -> None:
    """From now on, files opened for writing under ``folder`` (whose name contains ``only``)
    take no data."""
    builtins.open = io.open = full_open(folder, only)


def full_open(folder: str | Path, only: str = ""):
    """An ``open`` for which ``folder`` is full (for files whose name contains ``only``); for
    tests: ``monkeypatch.setattr("builtins.open", full_open(d))`` and the same for io.open."""
    root = os.path.realpath(folder)

    def opener(file, mode="r", *args, **kwargs):
        f = _real_open(file, mode, *args, **kwargs)
        writing = any(c in mode for c in "wax+")
        path = os.path.realpath(_path_of(file))
        if writing and path.startswith(root + os.sep) and only in os.path.basename(path):
            return _FullFile(f)
        return f

    return opener


SCRIPT = """
import sys
sys.path.insert(0, {here!r})
import full_disk
full_disk.install({folder!r}, {only!r})
sys.argv = ["locoplan", *{args!r}]
from locoplan.cli import main
main()
"""


def script(folder: str | Path, *args: str, only: str = "") -> str:
    """``python -c`` text running ``locoplan ARGS`` with ``folder`` full (for files whose name
    contains ``only``)."""
    return SCRIPT.format(here=str(Path(__file__).resolve().parent), folder=str(folder),
                         only=only, args=[str(a) for a in args])
