"""Run a grid of trials x seeds, resumably, and keep every finished trial on disk.

The engine of the sweep: expand the grid (grid.py), compose every point's config and run the
trial function's own checks on it (``fn.validate``, e.g. building the terrain) before anything
is written, skip the trials already finished (store.py), run the rest in isolated workers
(executors.py) and record each one as it ends. What a trial is comes in as a
:class:`TrialRunner` (locoplan's: locoplan/experiment/sweep.py).
"""

from __future__ import annotations

import contextlib
import datetime as _dt
import functools
import inspect
import os
import re
import sys
from collections.abc import Callable, Generator, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any, TextIO, cast

from omegaconf import DictConfig, OmegaConf

from locoplan.batch import store
from locoplan.batch.executors import (
    KEEP,
    Outcome,
    TrialTask,
    check_ray,
    iter_local,
    iter_ray,
    resolve_trial_fn,
    start_fork_server,
)
from locoplan.batch.grid import Grid, GridPoint, expand_grid, seed_override
from locoplan.batch.progress import CheckProgress, Progress
from locoplan.batch.status import Status
from locoplan.batch.store import SweepError
from locoplan.config import ComposeCache, compose_config, to_yaml, with_values
from locoplan.errors import LocoplanError
from locoplan.outdir import check_out_dir

BACKENDS = ("local", "ray")
DEFAULT_TIMEOUT_S = 900.0
MAX_TIMEOUT_S = 2_147_483
"""The longest --timeout [s]: poll(2), on which a worker's join waits, takes at most 2**31 - 1
milliseconds (a longer one raised OverflowError in the sweep)."""
NAME_PATTERN = r"[A-Za-z0-9_.][A-Za-z0-9_.-]*"
"""A sweep name: letters, digits, '_', '-', '.' (not starting with '-')."""


@dataclass(frozen=True)
class TrialRunner:
    """The trials a sweep runs, as far as the engine needs to know them: the seam between the
    engine and a trial's code, of which it imports only ``fn`` (here, for ``fn.validate``, and
    in every worker)."""

    fn: str
    """``module:function`` or ``file.py:function``: ``fn(cfg, out_dir) -> record`` (a dict with
    ``success`` and ``reason``), with optional ``fn.validate(cfg[, parts])`` and ``fn.keep``."""
    preload: tuple[str, ...] = ()
    """Modules the fork server imports once for all trials, so that each starts with them."""
    preload_kept: tuple[str, ...] = ()
    """Preloaded too when the sweep keeps files (``--keep`` failures or all)."""
    file_keys: tuple[str, ...] = ()
    """Config keys naming an input file whose contents are part of a trial's identity (hashed
    with the config: :func:`store.config_hash`)."""
    labels: tuple[tuple[str, str], ...] = ()
    """``(field, config key)``: a record field every record carries (unless the trial's result
    sets it), the config's value at the key, else the swept value named ``field``."""
    versions: tuple[str, ...] = ()
    """The distributions whose versions sweep.yaml records (those that change a trial's
    numbers)."""

    def preloads(self, keep: str) -> tuple[str, ...]:
        """The fork server's preload for a sweep with ``--keep keep``."""
        return (*self.preload, *(self.preload_kept if keep != "none" else ()))


@dataclass(frozen=True)
class PlannedTrial:
    """One (grid point, seed): its hash id, folder name, resolved config, swept values and the
    runner's labels (:attr:`TrialRunner.labels`)."""

    trial_id: str
    dirname: str
    config_yaml: str
    point: dict[str, Any]
    labels: dict[str, Any]


@dataclass(frozen=True)
class TrialFailure:
    trial_id: str
    point: dict[str, Any]
    status: str
    error: str


@dataclass(frozen=True)
class SweepSummary:
    """What a sweep did. ``failures``: trials of this grid whose status is not ``ok``;
    ``pending``: trials left without a record (their worker was interrupted by a signal)."""

    out_dir: Path
    total: int
    resumed: int
    ran: int
    successes: int
    failures: tuple[TrialFailure, ...]
    pending: int = 0

    @property
    def ok(self) -> bool:
        return not self.failures and not self.pending


def _container(cfg: DictConfig) -> dict[str, Any]:
    data = OmegaConf.to_container(cfg, resolve=True)
    assert isinstance(data, dict)
    return cast(dict[str, Any], data)  # a DictConfig's keys are str


def _seed_configs(point_overrides: Sequence[str], seeds: int,
                  compose: Callable[[list[str]], DictConfig]) -> list[DictConfig]:
    """The point's config for seeds 0..K-1. Composes twice and derives the rest by setting
    ``seed``, unless some other value depends on the seed (then every seed is composed)."""
    first = compose([*point_overrides, seed_override(0)])
    if seeds == 1:
        return [first]
    second = compose([*point_overrides, seed_override(1)])
    a, b = _container(first), _container(second)
    a.pop("seed", None)
    b.pop("seed", None)
    if a != b:
        rest = [compose([*point_overrides, seed_override(s)]) for s in range(2, seeds)]
        return [first, second, *rest]
    return [first, second, *(with_values(first, seed=s) for s in range(2, seeds))]


def _at_point(exc: LocoplanError, grid: Grid, point: GridPoint) -> LocoplanError:
    """``exc`` with the grid point it came from appended (unless it names its override)."""
    swept = set(grid.swept_keys)
    ovs = [o for o in point.overrides if o.split("=", 1)[0].lstrip("+~") in swept]
    if not ovs or exc.what.startswith("override '") or any(
            o.split("=", 1)[1] in exc.what for o in ovs):
        return exc  # it names the override or its value already
    return type(exc)(exc.what, f"{exc.message} (grid point {' '.join(ovs)})")


def plan_trials(grid: Grid, seeds: int,
                compose: Callable[[list[str]], DictConfig] | None = None,
                validate: Callable[..., Any] | None = None,
                progress: TextIO | None = None,
                trials: TrialRunner | None = None) -> list[PlannedTrial]:
    """Compose every trial's config, seed-major: all points with seed 0, then all with seed 1,
    ... so that early results cover the grid. ``validate`` (the trial function's checks) runs
    on every point's seed-0 config; one that takes ``parts`` is given one dict for all points,
    to build what points share (a terrain, a robot) once. The first bad point raises a
    LocoplanError that names it. ``compose`` defaults to :func:`compose_config` with one
    :class:`ComposeCache` for the grid (one Hydra composition per distinct set of group
    overrides: points that differ in values only cost none). ``progress``: where the count of
    points checked goes (:class:`CheckProgress`; default stderr, nothing for a small grid).
    ``trials``: the runner whose ``file_keys`` are hashed and ``labels`` read (none if None)."""
    if compose is None:
        compose = functools.partial(compose_config, cache=ComposeCache())
    if validate is not None and "parts" in inspect.signature(validate).parameters:
        validate = functools.partial(validate, parts={})
    file_keys = trials.file_keys if trials is not None else ()
    labels = trials.labels if trials is not None else ()
    bar = CheckProgress(total=len(grid.points), seeds=seeds, stream=progress)
    digests: dict[str, str] = {}  # each input file is read once
    # per point, per seed: (hash, resolved YAML, labels' config values)
    per_point: list[list[tuple[str, str, dict[str, Any]]]] = []
    try:
        for p in grid.points:
            try:
                cfgs = _seed_configs(p.overrides, seeds, compose)
                if validate is not None:
                    validate(cfgs[0])
            except LocoplanError as exc:
                raise _at_point(exc, grid, p) from None
            per_point.append([(store.config_hash(cfg, s, digests, file_keys), to_yaml(cfg),
                               {f: OmegaConf.select(cfg, key, default=None) for f, key in labels})
                              for s, cfg in enumerate(cfgs)])
            bar.update()
    finally:
        bar.close()
    out: list[PlannedTrial] = []
    seen: dict[str, dict[str, Any]] = {}
    for s in range(seeds):
        for point, runs in zip(grid.points, per_point, strict=True):
            h, config_yaml, found = runs[s]
            values = {**point.as_dict(), "seed": s}
            found = {f: str(values[f]) if v is None and f in values else v
                     for f, v in found.items()}
            if h in seen:
                raise SweepError(f"point {values}", f"composes the same config as {seen[h]} "
                                 "(a value given twice?)")
            seen[h] = values
            out.append(PlannedTrial(h, f"{store.trial_tag(point.as_dict(), s)}-{h}",
                                    config_yaml, values, found))
    return out


def _check_options(name: str, seeds: int, jobs: int | None, backend: str, address: str | None,
                   timeout_s: float | None, retries: int, keep: str = "none") -> None:
    if not re.fullmatch(NAME_PATTERN, name):
        raise SweepError(f"--name {name}", "use letters, digits, '_', '-' and '.' only")
    if seeds < 1:
        raise SweepError(f"--seeds {seeds}", "expected at least 1 seed")
    if jobs is not None and jobs < 1:
        raise SweepError(f"--jobs {jobs}", "expected at least 1 job")
    if backend not in BACKENDS:
        raise SweepError(f"--backend {backend}", f"expected one of {', '.join(BACKENDS)}")
    if backend == "ray":
        check_ray()
    if address and backend != "ray":
        raise SweepError(f"--address {address}", "joining a cluster needs --backend ray")
    # nan and inf too; a longer wait than a worker's join can make was a traceback
    if timeout_s is not None and not 0 < timeout_s <= MAX_TIMEOUT_S:
        raise SweepError(f"--timeout {timeout_s:g}", "expected a positive number of seconds, at "
                         f"most {MAX_TIMEOUT_S} (24 days, the longest wait a worker's join can "
                         "make; on the command line 0 or inf: no limit)")
    if retries < 0:
        raise SweepError(f"--retries {retries}", "expected 0 or more")
    if keep not in KEEP:
        raise SweepError(f"--keep {keep}", f"expected one of {', '.join(KEEP)}")


def _meta(name: str, grid: Grid, seeds: int, base_cfg: DictConfig, n_trials: int,
          settings: dict[str, Any], previous: dict[str, Any],
          versions: Sequence[str]) -> dict[str, Any]:
    runs = list(previous.get("previous_runs") or [])
    if previous:
        runs.append({k: previous.get(k) for k in ("started", "overrides", "seeds", "git")})
    return {
        "name": name,
        "started": _dt.datetime.now(_dt.UTC).isoformat(timespec="seconds"),
        "overrides": list(grid.overrides),
        "seeds": seeds,
        "grid": {"base_overrides": list(grid.base_overrides),
                 "swept": {k: list(v) for k, v in grid.swept},
                 "points": len(grid.points), "trials": n_trials},
        **settings,
        "git": store.git_commit(),
        "versions": store.package_versions(versions),
        "base_config": _container(base_cfg),
        "previous_runs": runs,
    }


def _stop(outcomes: Generator[Outcome, None, None], bar: Progress) -> None:
    outcomes.close()  # now, not at garbage collection: kills the workers still running
    bar.close()


def run_sweep(
    overrides: Sequence[str], name: str, seeds: int, *, trials: TrialRunner,
    out_dir: Path | None = None, jobs: int | None = None, backend: str = "local",
    address: str | None = None, resume: bool = False, retry_failed: bool = False,
    timeout_s: float | None = DEFAULT_TIMEOUT_S, retries: int = 0,
    progress: TextIO | None = None, keep: str = "failures",
) -> SweepSummary:
    """Run every grid point of ``overrides`` with seeds 0..``seeds``-1 and record the trials.

    Writes into ``out_dir`` (default ``results/sweeps/<name>``). ``resume`` skips trials whose
    trial.json exists (``retry_failed`` also reruns those with status error/crashed/timeout);
    without ``resume`` a directory that already holds a sweep is refused. ``timeout_s`` [s]
    bounds one attempt's wall time; ``retries`` reruns error/crashed attempts. ``trials``: what
    runs (:class:`TrialRunner`); its ``fn`` is imported inside each worker process.
    ``keep`` (failures, all, none): the trials whose ``fn.keep`` files (locoplan's trial:
    plan.json, trial.png and side.png) are written into their folders.
    Raises a LocoplanError (ConfigError, SweepError) before writing anything on bad input.
    """
    _check_options(name, seeds, jobs, backend, address, timeout_s, retries, keep)
    grid = expand_grid(overrides)
    preload = trials.preloads(keep)
    if backend == "local":  # its imports run while this process imports, composes, validates
        start_fork_server(preload)
    fn = resolve_trial_fn(trials.fn)
    cache = ComposeCache()
    # the constant overrides only: a swept input file (terrain.path) is not a file yet
    base_cfg = compose_config([*grid.base_overrides, seed_override(0)],
                              terrain_file=not set(trials.file_keys) & set(grid.swept_keys),
                              cache=cache)
    planned = plan_trials(grid, seeds, functools.partial(compose_config, cache=cache),
                          validate=getattr(fn, "validate", None), progress=progress,
                          trials=trials)
    out = Path(out_dir) if out_dir is not None else Path("results") / "sweeps" / name
    check_out_dir(out, f"--out '{out}'" if out_dir is not None else f"sweep folder '{out}'")
    existing = store.index_trials(out)
    previous = store.read_sweep_yaml(out)
    if (existing or previous) and not resume:
        raise SweepError(str(out), "already holds a sweep; pass --resume to continue it "
                         "(or choose another --name/--out)")

    # held until the sweep ends, and released when it raises (the kernel drops it if killed)
    with store.lock_sweep(out):
        store.clear_sweep_leftovers(out)  # of a sweep killed by SIGKILL here before
        settings = {"trial_fn": trials.fn, "backend": backend, "jobs": jobs,
                    "timeout_s": timeout_s, "retries": retries, "keep": keep}
        store.write_sweep_yaml(out, _meta(name, grid, seeds, base_cfg, len(planned), settings,
                                          previous, trials.versions))
        records = {r["trial_id"]: r for r in store.load_records(out) if "trial_id" in r}
        sys_path = tuple(os.getcwd() if p == "" else p for p in sys.path)
        tasks, by_id = [], {}
        for t in planned:
            by_id[t.trial_id] = t
            old = records.get(t.trial_id)
            if old is not None and (not retry_failed or old.get("status") == Status.OK):
                continue
            tdir = existing.get(t.trial_id, out / t.dirname)
            store.write_config(tdir, t.config_yaml)
            tasks.append(TrialTask(t.trial_id, t.config_yaml, str(tdir.resolve()), trials.fn,
                                   timeout_s, retries, sys_path, keep, preload))
        to_run = {k.trial_id for k in tasks}
        kept = [records[t.trial_id] for t in planned if t.trial_id not in to_run]
        bar = Progress(total=len(planned), resumed=len(kept), stream=progress, label=name,
                       resumed_successes=sum(bool(r.get("success")) for r in kept))
        bar.draw()
        outcomes: Generator[Outcome, None, None] = (
            iter_local(tasks, jobs or os.cpu_count() or 1) if backend == "local"
            else iter_ray(tasks, jobs, address)
        )
        try:
            for oc in outcomes:
                t = by_id[oc.trial_id]
                if oc.record.get("status") == Status.INTERRUPTED:
                    continue  # not finished: stays pending for --resume
                rec = {"trial_id": t.trial_id, "point": t.point, **oc.record}
                rec.setdefault("seed", t.point["seed"])
                for f, v in t.labels.items():
                    rec.setdefault(f, v)
                store.write_record(existing.get(t.trial_id, out / t.dirname), rec, oc.log)
                records[t.trial_id] = rec
                bar.update(rec)
                # after every trial, so that a sweep killed by SIGKILL (no finally) leaves a table
                # of every recorded trial; a rewrite of 1000 rows takes about 65 ms
                store.write_trials_csv(out, records.values(), grid.swept_keys)
        except BaseException:
            _stop(outcomes, bar)
            # the table of what finished, if the disk takes it; the first error is said
            with contextlib.suppress(LocoplanError):
                store.write_trials_csv(out, store.load_records(out), grid.swept_keys)
            raise
        _stop(outcomes, bar)
        store.write_trials_csv(out, store.load_records(out), grid.swept_keys)

        mine = [records[t.trial_id] for t in planned if t.trial_id in records]
        failures = tuple(
            TrialFailure(r["trial_id"], dict(r.get("point") or {}), str(r.get("status")),
                         str(r.get("error", "")))
            for r in mine if r.get("status") != Status.OK
        )
        return SweepSummary(out, len(planned), len(kept), len(tasks),
                            sum(bool(r.get("success")) for r in mine), failures,
                            pending=len(planned) - len(mine))
