"""A sweep's files on disk: trial folders, atomic writes, trial.json records and trials.csv.

Layout of a sweep directory::

    sweep.yaml                 the grid, the resolved base config, git commit, package versions
    trials.csv                 one row per finished trial (rebuilt from every trial.json)
    <tag>-<hash>/config.yaml   the trial's resolved config (written before the trial starts)
    <tag>-<hash>/trial.json    the trial's record (written last, atomically: it marks "finished")
    <tag>-<hash>/log.txt       the tail of the worker's stdout and stderr

``<hash>`` is the first 12 hex digits of the SHA-1 of the resolved config (YAML, sorted keys), the
seed and the SHA-256 of each input file the config names (the trial's ``file_keys``, e.g. a
terrain image), if any; ``<tag>`` is a short readable label from the swept values. Lookup is by
``<hash>`` only.
"""

from __future__ import annotations

import hashlib
import json
import re
from collections.abc import Iterable, Mapping, Sequence
from pathlib import Path
from typing import Any

import yaml
from omegaconf import DictConfig, OmegaConf

from locoplan.errors import LocoplanError
from locoplan.outdir import (  # the one atomic writer and JSON form (also store's callers')
    atomic_write_text,
    jsonable,
    to_json,
)

HASH_LEN = 12
TRIAL_JSON = "trial.json"
CONFIG_YAML = "config.yaml"
SWEEP_YAML = "sweep.yaml"
TRIALS_CSV = "trials.csv"
LOG_TXT = "log.txt"
ATTEMPT_PREFIX = ".attempt-"
"""A trial attempt's temporary folder in the trial's folder (executors.run_isolated)."""
# Columns that lead trials.csv, in this order, after the swept keys.
LEAD_COLUMNS = ("trial_id", "status", "success", "reason")


class SweepError(LocoplanError):
    """A sweep directory or option that cannot be used (exit code 2)."""


def config_hash(cfg: DictConfig, seed: int, digests: dict[str, str] | None = None,
                file_keys: Sequence[str] = ()) -> str:
    """First 12 hex digits of SHA-1 over the resolved config (YAML, sorted keys), the seed and,
    for each of ``file_keys`` (config keys naming an input file whose *contents* are part of a
    trial's identity: an edited height map must run again) that names a file, the file's
    SHA-256. A config that names no file hashes as before file digests were added.
    ``digests``: a path -> SHA-256 memo shared by the calls of one sweep, so that each file is
    read once."""
    # yaml.safe_dump's text, on libyaml's C emitter where PyYAML has it (the same text:
    # tests/test_yaml_speed.py; a quarter of the time, 27 ms a trial in pure Python)
    text = yaml.dump(OmegaConf.to_container(cfg, resolve=True), sort_keys=True,
                     Dumper=getattr(yaml, "CSafeDumper", yaml.SafeDumper))
    text = f"{text}\nseed={int(seed)}\n"
    for key, digest in file_digests(cfg, file_keys, digests).items():
        text += f"{key} sha256={digest}\n"
    return hashlib.sha1(text.encode()).hexdigest()[:HASH_LEN]


def file_digests(cfg: DictConfig, file_keys: Sequence[str],
                 memo: dict[str, str] | None = None) -> dict[str, str]:
    """``{key: sha256 hex}`` of every ``file_keys`` value of ``cfg`` that names a file."""
    memo = {} if memo is None else memo
    out = {}
    for key in file_keys:
        value = OmegaConf.select(cfg, key, default=None)
        if isinstance(value, str) and value and Path(value).is_file():
            path = str(Path(value).resolve())
            if path not in memo:
                memo[path] = _sha256(path)
            out[key] = memo[path]
    return out


def _sha256(path: str) -> str:
    h = hashlib.sha256()
    with open(path, "rb") as f:
        for block in iter(lambda: f.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


def trial_tag(values: Mapping[str, Any], seed: int) -> str:
    """A short readable folder prefix from the swept values, joined by '+', e.g.
    ``coupled_fixed_T+0.15-s3`` (a file path contributes its name only: ``rubble10.png``;
    characters other than letters, digits, '.', '_' and '-' are dropped)."""
    parts = [re.sub(r"[^A-Za-z0-9._-]+", "", Path(v).name if isinstance(v, str) and "/" in v
                    else str(v)) for v in values.values()]
    tag = "+".join(p for p in parts if p)[:48]
    return f"{tag}-s{int(seed)}" if tag else f"s{int(seed)}"


def index_trials(sweep_dir: Path) -> dict[str, Path]:
    """Hash -> trial folder, for every folder in ``sweep_dir`` named ``<tag>-<hash>``."""
    out: dict[str, Path] = {}
    if not sweep_dir.is_dir():
        return out
    for p in sweep_dir.iterdir():
        h = p.name.rsplit("-", 1)[-1]
        if p.is_dir() and len(h) == HASH_LEN and re.fullmatch(r"[0-9a-f]+", h):
            out[h] = p
    return out


def read_record(trial_dir: Path) -> dict[str, Any] | None:
    """The trial's record, or None when it has not finished (no or unreadable trial.json)."""
    try:
        data = json.loads((trial_dir / TRIAL_JSON).read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return None
    return data if isinstance(data, dict) else None


def write_config(trial_dir: Path, cfg_yaml: str) -> None:
    """Write the trial's config.yaml before it runs."""
    trial_dir.mkdir(parents=True, exist_ok=True)
    atomic_write_text(trial_dir / CONFIG_YAML, cfg_yaml)


def clear_leftovers(trial_dir: Path) -> list[Path]:
    """Remove a trial folder's temporaries of a run killed by SIGKILL (which no ``finally``
    survives): attempt folders (:data:`ATTEMPT_PREFIX`) and atomic writes' ``.<name>.*.tmp``.
    Returns what it removed."""
    import shutil

    removed = []
    for p in trial_dir.glob(".*"):
        if p.is_dir() and not p.is_symlink() and p.name.startswith(ATTEMPT_PREFIX):
            shutil.rmtree(p, ignore_errors=True)
        elif p.is_file() and p.name.endswith(".tmp"):
            p.unlink(missing_ok=True)
        else:
            continue
        removed.append(p)
    return removed


def clear_sweep_leftovers(sweep_dir: Path) -> list[Path]:
    """Remove what a sweep killed by SIGKILL left in ``sweep_dir``: every trial folder's
    temporaries (:func:`clear_leftovers`; a finished trial's too, whose rerun with
    ``--retry-failed`` was killed) and the half-written temporaries of the sweep's own files
    (trials.csv, sweep.yaml; not others', e.g. a report being written beside them). Only for the
    holder of the sweep's lock (:func:`lock_sweep`): no attempt of another sweep is running then.
    Returns what it removed."""
    removed = [p for name in (TRIALS_CSV, SWEEP_YAML) for p in sweep_dir.glob(f".{name}.*.tmp")
               if p.is_file()]
    for p in removed:
        p.unlink(missing_ok=True)
    for trial_dir in index_trials(sweep_dir).values():
        removed += clear_leftovers(trial_dir)
    return removed


def write_record(trial_dir: Path, record: Mapping[str, Any], log: str = "") -> None:
    """Write log.txt, then trial.json (last: its presence means the trial finished)."""
    trial_dir.mkdir(parents=True, exist_ok=True)
    if log:
        atomic_write_text(trial_dir / LOG_TXT, log)
    atomic_write_text(trial_dir / TRIAL_JSON, to_json(record))


def load_records(sweep_dir: Path, damaged: list[tuple[Path, str]] | None = None
                 ) -> list[dict[str, Any]]:
    """Every finished trial's record in ``sweep_dir``, sorted by trial id.

    One record per grid point and seed: when a resumed sweep reran a point under a new hash (a
    default in configs/ or the terrain file changed), the newest trial.json supersedes the
    older one, whose folder stays on disk but no longer counts. A trial.json that exists but is
    not a record (unreadable, not JSON, or without ``success`` and ``reason``) does not count
    either; with ``damaged`` given, (its path, why) is appended there.
    """
    newest: dict[str, tuple[float, dict[str, Any]]] = {}
    for tid, p in sorted(index_trials(sweep_dir).items()):
        rec = read_record(p)
        why = record_fault(rec)
        if why:
            if damaged is not None and (p / TRIAL_JSON).exists():
                damaged.append((p / TRIAL_JSON, why))
            continue
        assert rec is not None  # record_fault says so
        point = rec.get("point")
        key = json.dumps(point, sort_keys=True, default=str) if point else f"id:{tid}"
        mtime = (p / TRIAL_JSON).stat().st_mtime
        if key not in newest or mtime >= newest[key][0]:
            newest[key] = (mtime, rec)
    return sorted((r for _, r in newest.values()), key=lambda r: str(r.get("trial_id", "")))


def record_fault(rec: Any) -> str:
    """Why ``rec`` (a parsed trial.json, or None) is not a trial record; "" when it is one.
    A record's ``point`` is the mapping of its swept values (a list or a string there, as a
    hand edit leaves, was a traceback in the report and the resume)."""
    if rec is None:
        return "unreadable or not a JSON object"
    if "success" not in rec or "reason" not in rec:
        return "not a trial record (no success and reason)"
    if rec.get("point") is not None and not isinstance(rec["point"], Mapping):
        return f"not a trial record (its point is a {type(rec['point']).__name__}, not a mapping)"
    return ""


def table_rows(records: Iterable[Mapping[str, Any]],
               swept_keys: Sequence[str] = ()) -> tuple[list[str], list[dict[str, Any]]]:
    """Columns and rows of trials.csv: swept keys (``point`` expanded), seed, then every field.

    Columns: ``swept_keys`` in grid order (then any other point key seen), ``seed``, the
    :data:`LEAD_COLUMNS`, then every other record field in first-seen order. A swept key wins over
    a record field of the same name.
    """
    records = list(records)
    point_keys: list[str] = [k for k in swept_keys if k != "seed"]
    fields: list[str] = []
    rows = []
    for r in records:
        point = dict(r.get("point") or {})
        for k in point:
            if k not in point_keys and k != "seed":
                point_keys.append(k)
        row = {k: v for k, v in r.items() if k != "point"}
        row.update(point)
        for k in row:
            if k not in fields:
                fields.append(k)
        rows.append(row)
    lead = [*point_keys, "seed", *LEAD_COLUMNS]
    rows.sort(key=lambda row: tuple(_sort_key(row.get(k)) for k in (*point_keys, "seed")))
    columns = lead + [f for f in fields if f not in lead]
    return columns, rows


def write_trials_csv(sweep_dir: Path, records: Iterable[Mapping[str, Any]],
                     swept_keys: Sequence[str] = ()) -> Path:
    """Write ``trials.csv`` atomically; nested values (lists, mappings) are stored as JSON."""
    import csv
    import io

    columns, rows = table_rows(records, swept_keys)
    buf = io.StringIO()
    w = csv.DictWriter(buf, fieldnames=columns, extrasaction="ignore", lineterminator="\n")
    w.writeheader()
    for row in rows:
        w.writerow({k: _cell(row.get(k)) for k in columns})
    path = sweep_dir / TRIALS_CSV
    atomic_write_text(path, buf.getvalue())
    return path


def _sort_key(v: Any) -> tuple[int, float, str]:
    if isinstance(v, (int, float)) and not isinstance(v, bool):
        return (0, float(v), "")
    return (1, 0.0, "" if v is None else str(v))


def _cell(v: Any) -> Any:
    if v is None:
        return ""
    if isinstance(v, (dict, list)):
        return json.dumps(v, sort_keys=True)
    return v


LOCK_FILE = ".sweep.lock"


def lock_sweep(sweep_dir: Path):
    """Hold the sweep folder's lock for as long as the returned file stays open (the sweep's
    run); SweepError when another sweep holds it (a second ``--resume`` on a running sweep had
    run every trial twice into the same folders). The kernel drops the lock when its holder
    dies, even by SIGKILL, so a killed sweep never leaves the folder locked."""
    import fcntl

    sweep_dir.mkdir(parents=True, exist_ok=True)
    f = open(sweep_dir / LOCK_FILE, "a+")  # noqa: SIM115 -- held open for the whole sweep
    try:
        fcntl.flock(f.fileno(), fcntl.LOCK_EX | fcntl.LOCK_NB)
    except OSError:
        f.close()
        raise SweepError(str(sweep_dir), "is being written by another sweep right now; wait "
                         "for it to end, or use another --out") from None
    return f


def read_sweep_yaml(sweep_dir: Path) -> dict[str, Any]:
    path = sweep_dir / SWEEP_YAML
    try:
        text = path.read_text(encoding="utf-8")
    except OSError:
        return {}
    except UnicodeDecodeError:
        raise SweepError(str(path), "expected the sweep.yaml a sweep writes: it is not UTF-8 "
                         "text") from None
    try:
        data = yaml.safe_load(text)
    except yaml.YAMLError as exc:
        raise SweepError(str(path), "expected the sweep.yaml a sweep writes: it is not YAML ("
                         + " ".join(str(exc).split())[:200] + ")") from None
    if data is None:  # an empty file: nothing recorded
        return {}
    fault = _sweep_yaml_fault(data)
    if fault:
        raise SweepError(str(path), f"expected the sweep.yaml a sweep writes: {fault}")
    return data


SWEEP_YAML_SHAPES: dict[str, tuple[type, ...]] = {
    "name": (str,), "started": (str,), "overrides": (list,), "seeds": (int,), "grid": (dict,),
    "git": (dict,), "base_config": (dict,), "previous_runs": (list,)}
"""The type of each sweep.yaml key that sweep and report read (null is allowed for each)."""


def _sweep_yaml_fault(data: Any) -> str:
    """What in a parsed sweep.yaml is not what a sweep writes ("" when nothing): a hand edit
    that gave a key another type was a traceback in report and in a resumed sweep."""
    def kind(v: Any) -> str:
        return {dict: "a mapping", list: "a list", str: "a string", int: "an integer",
                bool: "a boolean", float: "a number"}.get(type(v), f"a {type(v).__name__}")

    if not isinstance(data, dict):
        return f"a mapping, but it is {kind(data)}"
    nested = {"grid.swept": (data.get("grid"), "swept", (dict,)),
              "base_config.terrain": (data.get("base_config"), "terrain", (dict,))}
    checks = [(k, data.get(k), t) for k, t in SWEEP_YAML_SHAPES.items()]
    checks += [(k, parent.get(sub) if isinstance(parent, dict) else None, t)
               for k, (parent, sub, t) in nested.items()]
    for key, value, types in checks:
        if value is not None and (not isinstance(value, types) or isinstance(value, bool)):
            want = " or ".join(kind(t()) for t in types)
            return f"'{key}' is {kind(value)}, not {want}"
    if isinstance(data.get("overrides"), list) and not all(
            isinstance(o, str) for o in data["overrides"]):
        return "'overrides' is not a list of strings"
    return ""


def write_sweep_yaml(sweep_dir: Path, meta: Mapping[str, Any]) -> None:
    sweep_dir.mkdir(parents=True, exist_ok=True)
    text = yaml.safe_dump(jsonable(meta), sort_keys=False, allow_unicode=True)
    atomic_write_text(sweep_dir / SWEEP_YAML, text)


def git_commit(start: Path | None = None) -> dict[str, Any]:
    """``{"commit": sha, "dirty": bool}`` of the git checkout holding locoplan, or nulls."""
    import subprocess

    here = Path(start) if start else Path(__file__).resolve().parent
    try:
        sha = subprocess.run(["git", "rev-parse", "HEAD"], cwd=here, capture_output=True,
                             text=True, timeout=10, check=True).stdout.strip()
        st = subprocess.run(["git", "status", "--porcelain", "--untracked-files=no"], cwd=here,
                            capture_output=True, text=True, timeout=10, check=True).stdout
    except (OSError, subprocess.SubprocessError):
        return {"commit": None, "dirty": None}
    return {"commit": sha, "dirty": bool(st.strip())}


def package_versions(names: Sequence[str]) -> dict[str, str | None]:
    """Versions of Python and of the distributions ``names`` (those that change a trial's
    numbers; None: not installed; locoplan's from its source when it is not installed)."""
    import platform
    from importlib import metadata

    out: dict[str, str | None] = {"python": platform.python_version()}
    for n in names:
        try:
            out[n] = metadata.version(n)
        except metadata.PackageNotFoundError:
            out[n] = None
    if out.get("locoplan", "") is None:  # a source checkout that is not installed
        import locoplan

        out["locoplan"] = f"{locoplan.__version__} (not installed)"
    return out
