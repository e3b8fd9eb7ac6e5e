"""Output folders and files: check folders before any work, create them, undo what a failed
run created; write every result file atomically.

Every command that writes (plan, sweep, report, bench) checks its output folder first, so that an
unusable one (an existing file, a path under a file, a read-only place) is one line and exit
code 2 before anything runs or is written. Every file a command writes goes through
:func:`atomic_write_bytes` (text, NumPy archives, and figures through
:func:`locoplan.plots.save_png`): a reader, a resumed sweep after SIGKILL or a user after a full
disk sees the old file or the whole new one, never a 0-byte or truncated one; a failed write is
a :class:`~locoplan.errors.WriteError` naming the file.
"""

from __future__ import annotations

import errno
import io
import json
import math
import os
import shutil
import socket
import tempfile
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from locoplan.errors import LocoplanError, WriteError

FULL = (errno.ENOSPC, errno.EDQUOT)
"""errno values of a full filesystem or an exhausted quota."""


def write_error(path: Path | str, exc: OSError) -> WriteError:
    """The one-line error for an OSError while writing ``path``."""
    why = exc.strerror or str(exc)
    hint = ("; free some space (or write elsewhere with --out), then run again"
            if exc.errno in FULL else "")
    return WriteError(str(path), f"cannot write the file: {why}{hint}")


def jsonable(value: Any) -> Any:
    """``value`` as strict JSON data: numpy scalars and arrays become Python ones, NaN/inf None."""
    if isinstance(value, Mapping):
        return {str(k): jsonable(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [jsonable(v) for v in value]
    if hasattr(value, "tolist") and not isinstance(value, (str, bytes)):
        return jsonable(value.tolist())
    if isinstance(value, float) and not math.isfinite(value):
        return None
    if isinstance(value, str):
        return str(value)  # a plain str (a Reason or Status member: its value, for YAML too)
    if value is None or isinstance(value, (bool, int, float)):
        return value
    return str(value)


def to_json(record: Mapping[str, Any]) -> str:
    """The one JSON form of every record locoplan writes (trial.json, plan.json): strict JSON
    (:func:`jsonable`), indented by 2."""
    return json.dumps(jsonable(record), indent=2, allow_nan=False) + "\n"


def atomic_write_bytes(path: Path | str, data: bytes) -> None:
    """Write ``data`` to a temporary file in the same folder, fsync it, then rename it over
    ``path``: the old file or the whole new one, never part of it. An OSError (a full disk, a
    read-only folder) removes the temporary file and raises :class:`WriteError` naming
    ``path``."""
    path = Path(path)
    try:
        fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    except OSError as exc:
        raise write_error(path, exc) from None
    try:
        os.fchmod(fd, 0o644)
        with os.fdopen(fd, "wb") as f:
            f.write(data)
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, path)
    except OSError as exc:
        Path(tmp).unlink(missing_ok=True)
        raise write_error(path, exc) from None
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def atomic_write_text(path: Path | str, text: str) -> None:
    """:func:`atomic_write_bytes` of ``text`` in UTF-8."""
    atomic_write_bytes(path, text.encode("utf-8"))


def write_npz(path: Path | str, **arrays: Any) -> None:
    """``np.savez_compressed(path, **arrays)``, atomically (the same archive, built in memory)."""
    import numpy as np

    buf = io.BytesIO()
    np.savez_compressed(buf, **arrays)
    atomic_write_bytes(path, buf.getvalue())


def check_out_dir(path: Path, what: str) -> None:
    """Raise LocoplanError (``what``: the option, e.g. ``--out 'x'``) unless ``path`` is a
    folder or can be created as one: not an existing file, not under a file, and its nearest
    existing ancestor writable."""
    path = Path(path)
    if path.exists() and not path.is_dir():
        raise LocoplanError(what, "expected a folder, but it is an existing file")
    anc = path
    while not anc.exists() and anc.parent != anc:
        anc = anc.parent
    if not anc.is_dir():
        raise LocoplanError(what, f"expected a folder, but '{anc}' is a file")
    if not os.access(anc, os.W_OK | os.X_OK):
        raise LocoplanError(what, f"expected a folder I can write, but '{anc}' is not writable")


def make_dirs(path: Path, what: str) -> list[Path]:
    """``mkdir -p path``; returns the folders it created, outermost first (for
    :func:`remove_created`). An OSError becomes a LocoplanError naming ``what``."""
    path = Path(path)
    missing = []
    p = path
    while not p.exists() and p.parent != p:
        missing.append(p)
        p = p.parent
    try:
        path.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        remove_created(list(reversed(missing)))
        raise LocoplanError(what, f"cannot create the folder: {exc.strerror or exc}") from None
    return list(reversed(missing))


def remove_created(created: list[Path]) -> None:
    """Remove the folders :func:`make_dirs` created, innermost first, if they are still empty."""
    for p in reversed(created):
        try:
            p.rmdir()
        except OSError:
            return


STAGING_INFIX = ".tmp-"
"""A staging folder's name: ``.<out name>.tmp-<host>-<pid>`` (:func:`staging_dir`)."""


def staging_dir(out_dir: Path) -> Path:
    """The hidden sibling folder in which this process builds ``out_dir`` before renaming it
    into place: ``.<name>.tmp-<host>-<pid>``, so that a later run can tell a folder left by a
    run killed by SIGKILL (which no ``finally`` survives) from one a running run is filling."""
    out_dir = Path(out_dir)
    return out_dir.parent / f".{out_dir.name}{STAGING_INFIX}{socket.gethostname()}-{os.getpid()}"


def _pid_alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except OSError:  # EPERM: another user's process, alive
        return True
    return True


def clear_stale_staging(out_dir: Path) -> list[Path]:
    """Remove the staging folders of ``out_dir`` (:func:`staging_dir`) whose process is dead:
    made on this host by a pid that no longer runs, or by this process's own pid (then by an
    earlier process the pid was reused from: this one has not made its folder yet). A folder of
    another live process, of another host (a shared file system) or of another output folder is
    left alone. Also removes ``.<name>.tmp``, the staging folder of earlier locoplan versions,
    which named no process. Call it before making this process's folder; returns the folders
    removed."""
    out_dir = Path(out_dir)
    prefix = f".{out_dir.name}{STAGING_INFIX}{socket.gethostname()}-"
    removed: list[Path] = []
    try:
        entries = list(out_dir.parent.iterdir()) if out_dir.parent.is_dir() else []
    except OSError:
        return removed
    for p in entries:
        if p.name.startswith(prefix):
            pid = p.name[len(prefix):]
            if not pid.isdigit() or int(pid) <= 0 or (
                    int(pid) != os.getpid() and _pid_alive(int(pid))):
                continue
        elif p.name != f".{out_dir.name}.tmp":
            continue
        if p.is_dir() and not p.is_symlink():
            shutil.rmtree(p, ignore_errors=True)
            removed.append(p)
    return removed
