"""Typer commands ``sweep`` and ``report`` (registered on the app in locoplan/cli.py).

Thin: parse options, call :func:`~locoplan.experiment.sweep.run_sweep` or
:func:`~locoplan.experiment.report.write_report`, print. Bad input prints one line
``error: <what>: <message>`` on stderr and exits 2; a sweep in which any trial ended as error,
crashed or timeout exits 1 after listing them.
"""

from __future__ import annotations

import math
import re
from enum import Enum
from pathlib import Path
from typing import Annotated

import typer

from locoplan.batch.executors import KEEP
from locoplan.batch.sweep import DEFAULT_TIMEOUT_S, NAME_PATTERN, SweepSummary
from locoplan.errors import LocoplanError, interrupt_exit_code
from locoplan.experiment.sweep import DEFAULT_TRIAL_FN

MAX_LISTED = 20


class Backend(str, Enum):
    local = "local"
    ray = "ray"


class Keep(str, Enum):
    """``--keep``'s choices (executors.KEEP; spelled out so that a type checker sees them)."""

    failures = "failures"
    all = "all"
    none = "none"


assert tuple(k.value for k in Keep) == KEEP, "Keep must list executors.KEEP"


def _shipped_presets() -> list[str]:
    """Names of the sweep presets shipped with locoplan (configs/sweep/*.yaml)."""
    from locoplan.paths import configs_dir

    return sorted(p.stem for p in (configs_dir() / "sweep").glob("*.yaml"))


def _fail(exc: LocoplanError) -> typer.Exit:
    typer.echo(f"error: {exc.what}: {exc.message}", err=True)
    return typer.Exit(exc.exit_code)


def _print_summary(s: SweepSummary) -> None:
    typer.echo(f"{s.total} trials ({s.resumed} already done, {s.ran} run): "
               f"{s.successes} succeeded; results in {s.out_dir}/trials.csv", err=True)
    if s.pending:
        typer.echo(f"{s.pending} trials were interrupted and left unfinished; run the same "
                   "command with --resume to run them", err=True)
    if not s.failures:
        return
    typer.echo(f"{len(s.failures)} trials did not finish cleanly:", err=True)
    for f in s.failures[:MAX_LISTED]:
        point = " ".join(f"{k}={v}" for k, v in f.point.items())
        typer.echo(f"  {f.status:<8} {f.trial_id}  {point}: {f.error}", err=True)
    if len(s.failures) > MAX_LISTED:
        typer.echo(f"  ... and {len(s.failures) - MAX_LISTED} more (see trials.csv)", err=True)


def sweep(
    overrides: Annotated[list[str] | None, typer.Argument(
        help="Hydra overrides; comma-separated values form a grid, e.g. "
             "planner=coupled,decoupled terrain.gap_width=0.10,0.20")] = None,
    name: Annotated[str | None, typer.Option(
        help="Sweep name; output goes to results/sweeps/NAME (default: the preset's name, "
             "else the --out folder's name)")] = None,
    seeds: Annotated[int | None, typer.Option(
        help="Run every grid point with seeds 0..K-1 (default: the preset's, else 1)")] = None,
    jobs: Annotated[int | None, typer.Option(
        help="Trials at once (local default: the number of cores; ray default: no cap)")] = None,
    backend: Annotated[Backend, typer.Option(help="Where trials run")] = Backend.local,
    address: Annotated[str | None, typer.Option(
        help="Ray cluster address to join (e.g. ray://head:10001 or auto); "
             "without it a local Ray starts")] = None,
    resume: Annotated[bool, typer.Option(
        "--resume", help="Continue the sweep in the output folder: skip every trial whose "
                         "trial.json exists, run the rest")] = False,
    retry_failed: Annotated[bool, typer.Option(
        "--retry-failed", help="With --resume, also rerun trials recorded as error, crashed "
                               "or timeout")] = False,
    timeout: Annotated[float, typer.Option(
        help="Wall-clock limit of one trial attempt, in seconds; 0 or inf for none")
    ] = DEFAULT_TIMEOUT_S,
    retries: Annotated[int, typer.Option(
        help="Rerun a trial that raised or crashed up to R more times")] = 0,
    out: Annotated[Path | None, typer.Option(
        help="Output folder (default results/sweeps/NAME)")] = None,
    preset: Annotated[str | None, typer.Option(
        help="A sweep from configs/sweep/ (shipped: " + ", ".join(_shipped_presets())
             + "; see each file's description); OVERRIDES are added to it")] = None,
    trial_fn: Annotated[str, typer.Option(
        help="The trial function, module:function or file.py:function (advanced)")
    ] = DEFAULT_TRIAL_FN,
    keep: Annotated[Keep, typer.Option(
        help="Whose plan.json, trial.png and side.png to keep in their trial folders: the "
             "unsuccessful trials', every trial's, or none")] = Keep.failures,
) -> None:
    """Run a grid of trials over seeds, each in its own process; resumable."""
    from locoplan.batch.grid import load_preset, merge_overrides
    from locoplan.batch.store import SweepError
    from locoplan.experiment.sweep import run_sweep

    ovs = list(overrides or [])
    try:
        if retry_failed and not resume:
            raise SweepError("--retry-failed", "only makes sense with --resume")
        if preset is not None:
            p = load_preset(preset)
            ovs = merge_overrides(p.overrides, ovs)
            name = name or p.name
            seeds = seeds if seeds is not None else p.seeds
        if name is None and out is not None:
            name = out.resolve().name  # the sweep is named after its folder
            if not re.fullmatch(NAME_PATTERN, name):
                raise SweepError(f"--out {out}", f"the folder's name '{name}' is not a sweep "
                                 "name (letters, digits, '_', '-', '.'); pass --name")
        if name is None:
            raise SweepError("--name", "a sweep needs a name (or an --out folder, or a --preset)")
        summary = run_sweep(
            ovs, name, seeds if seeds is not None else 1, out_dir=out, jobs=jobs,
            backend=backend.value, address=address, resume=resume, retry_failed=retry_failed,
            timeout_s=None if timeout in (0, math.inf) else timeout, retries=retries,
            trial_fn=trial_fn, keep=keep.value,
        )
    except LocoplanError as exc:
        raise _fail(exc) from None
    except KeyboardInterrupt as exc:  # Ctrl-C, or SIGTERM/SIGHUP (locoplan.cli.main)
        sig = getattr(exc, "name", "SIGINT")
        typer.echo(f"interrupted ({sig}): finished trials are kept; run the same command with "
                   "--resume to run the rest", err=True)
        raise typer.Exit(interrupt_exit_code(exc)) from None
    _print_summary(summary)
    if not summary.ok:
        raise typer.Exit(1)


def report(
    sweep_dir: Annotated[Path, typer.Argument(
        help="A sweep's output folder (holding sweep.yaml and the trial folders)")],
    out: Annotated[Path | None, typer.Option(
        help="Where to write report.md, report.csv and the plots (default: SWEEP_DIR)")] = None,
) -> None:
    """Summarize a sweep: success rate with 95 % Wilson interval, speed, failures, plots."""
    from locoplan.experiment.report import write_report

    try:
        path = write_report(sweep_dir, out)
    except LocoplanError as exc:
        raise _fail(exc) from None
    except KeyboardInterrupt as exc:  # each file it wrote is whole (atomic writes)
        typer.echo(f"interrupted ({getattr(exc, 'name', 'SIGINT')}): the report is not "
                   "finished; run the same command again", err=True)
        raise typer.Exit(interrupt_exit_code(exc)) from None
    typer.echo(str(path))
