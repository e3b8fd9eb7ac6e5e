"""The locoplan command line: plan, show, sweep, report, bench.

Thin: parse, compose, call, print.
"""

from __future__ import annotations

import os

# One BLAS thread: the planner's small eigen-solves (cma) are 3-5x slower with threaded BLAS,
# and sweeps run one trial per core anyway. Set before numpy is imported; a user's value wins.
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import json
import math
import shutil
import sys
import time
from pathlib import Path
from typing import Annotated

import typer

from locoplan.errors import (
    ConfigError,
    LocoplanError,
    WriteError,
    interrupt_exit_code,
    raise_on_termination,
)

app = typer.Typer(
    add_completion=False,
    no_args_is_help=True,
    context_settings={"help_option_names": ["-h", "--help"]},  # inherited by every command
    help="Plan and test quadruped walking over rough terrain (Mastalli et al., ICRA 2017).",
)


def fail(exc: LocoplanError) -> typer.Exit:
    typer.echo(f"error: {exc}", err=True)
    return typer.Exit(2)


def interrupted(exc: KeyboardInterrupt, what: str) -> typer.Exit:
    """One line saying the command was interrupted and ``what`` that means; exit 128 + the
    signal's number (130 for Ctrl-C, 143 for SIGTERM), the shell's convention."""
    sig = getattr(exc, "name", "SIGINT")
    typer.echo(f"interrupted ({sig}): {what}", err=True)
    return typer.Exit(interrupt_exit_code(exc))


def _summary(res: dict, out: Path, settle_time: float) -> str:
    """The one line plan prints: distance in the walking time (the simulated time less the
    standing settle, the time mean_velocity_mps is over), speed, seed, replan time, speed-up."""
    walking = max(0.0, res["sim_time_s"] - settle_time)
    p50 = res["planning_ms_p50"]
    # a trial that ends while the robot settles (a fall at its start) replans never: no median
    replan = f"replan p50 {p50:.1f} ms" if math.isfinite(p50) else "no replan"
    return (
        f"{res['reason']}: {res['distance_m']:.2f} m in {walking:.1f} s of walking "
        f"({res['mean_velocity_mps']:.3f} m/s), seed {res['seed']}, "
        f"{replan}, {res['real_time_factor']:.1f}x real time -> {out}"
    )


@app.command()
def plan(
    overrides: Annotated[list[str] | None, typer.Argument(
        help="Hydra overrides, e.g. terrain=flat seed=3 gait.velocity=0.2")] = None,
    out: Annotated[Path | None, typer.Option(
        help="Output folder (default results/plan/<timestamp>/)")] = None,
    no_sim: Annotated[bool, typer.Option(
        "--no-sim", help="Plan the whole course with a kinematic rollout; no simulation")] = False,
    video: Annotated[bool, typer.Option(
        "--video", help="Also render trial.mp4 (headless OpenGL: EGL or OSMesa)")] = False,
) -> None:
    """Plan and walk one trial; write config.yaml, trial.json, trajectory.npz and pictures."""
    from locoplan.config import compose_config, to_yaml

    try:
        cfg = compose_config(overrides or [])
        if no_sim:
            if video:
                raise LocoplanError("--video", "needs a simulation (drop --no-sim)")
            from locoplan.planning.rollout import rollout

            def plan_only(d: Path) -> dict:
                res = rollout(cfg, d)  # its summary has no footholds: count them in plan.json
                res["footholds"] = len(json.loads((d / "plan.json").read_text())["footholds"])
                return res

            out_dir = _out_dir(out)
            res = _in_fresh_dir(out_dir, plan_only, cfg, to_yaml)
            _warn_holes(res)
            typer.echo(f"planned {res['footholds']} footholds, reached: "
                       f"{str(res['reached']).lower()} ({res['detail']}) -> {out_dir}")
            return
        from locoplan.experiment.outcome import ScoringParams
        from locoplan.experiment.trial import run_trial
        from locoplan.scenario import Scenario

        scenario = Scenario(cfg)  # validates terrain, robot, planner before anything is written
        ScoringParams.from_config(cfg)  # and the limits that end the trial
        out_dir = _out_dir(out)

        def work(d: Path) -> dict:
            from locoplan.experiment.artifacts import write_trial_artifacts

            res = run_trial(cfg, d, scenario=scenario)
            write_trial_artifacts(d, cfg, scenario, res)
            return res

        res = _in_fresh_dir(out_dir, work, cfg, to_yaml)
        _warn_holes(res)
        typer.echo(_summary(res, out_dir, scenario.sim.settle_time))
        if video:  # after the trial's files are in out_dir: a failed render leaves them intact
            from locoplan.sim.video import render_trial_video

            typer.echo(f"video -> {render_trial_video(out_dir)}")
    except LocoplanError as exc:
        raise fail(exc) from None
    except KeyboardInterrupt as exc:  # Ctrl-C, or SIGTERM/SIGHUP via raise_on_termination
        raise interrupted(exc, "the trial was not finished and nothing was written") from None


@app.command()
def show(
    trial_dir: Annotated[Path, typer.Argument(
        help="A trial's folder (from plan, or a sweep's kept trial): config.yaml, trial.json, "
             "plan.json, trajectory.npz")],
    out: Annotated[Path | None, typer.Option(
        help="Where to write trial.png and side.png (default: TRIAL_DIR)")] = None,
) -> None:
    """Redraw a trial's pictures from its files: trial.png (top view of the walked region, the
    end marked) and side.png (terrain profile, heights, roll and pitch against time)."""
    from locoplan.experiment.pictures import load_trial_data, show_trial
    from locoplan.outdir import check_out_dir, make_dirs

    try:
        if out is not None:
            check_out_dir(out, f"--out '{out}'")
            load_trial_data(trial_dir)  # bad input before any folder is made
            make_dirs(out, f"--out '{out}'")
        for path in show_trial(trial_dir, out):
            typer.echo(str(path))
    except LocoplanError as exc:
        raise fail(exc) from None
    except KeyboardInterrupt as exc:
        raise interrupted(exc, "the pictures written so far are whole") from None


def _warn_holes(res: dict) -> None:
    """One stderr line when the plan put a foothold in a hole (trial.json / plan.json say so)."""
    from locoplan.planning.rollout import hole_warning

    line = hole_warning(res)
    if line:
        typer.echo(line, err=True)


def _out_dir(out: Path | None) -> Path:
    if out is not None:
        return out
    stamp = time.strftime("%Y%m%d-%H%M%S")
    return Path("results") / "plan" / stamp


def _in_fresh_dir(out_dir: Path, work, cfg, to_yaml) -> dict:
    """Run work(tmp) in a hidden sibling folder of this process (outdir.staging_dir), then move
    it to out_dir: nothing half-written is left behind if the work fails (nor the parent folders
    made for it); the folder of an earlier run killed by SIGKILL is removed first."""
    from locoplan.outdir import (
        atomic_write_text,
        check_out_dir,
        clear_stale_staging,
        make_dirs,
        remove_created,
        staging_dir,
        write_error,
    )

    out_dir = Path(out_dir)
    what = f"--out '{out_dir}'"
    check_out_dir(out_dir, what)
    try:
        if out_dir.exists() and any(out_dir.iterdir()):
            raise LocoplanError(what, "expected a new or empty folder")
    except OSError as exc:
        raise LocoplanError(what, f"cannot read the folder: {exc.strerror or exc}") from None
    created = make_dirs(out_dir.parent, what)
    clear_stale_staging(out_dir)  # what a run killed by SIGKILL left; never a running one's
    tmp = staging_dir(out_dir)
    try:
        try:
            tmp.mkdir()
        except OSError as exc:
            raise LocoplanError(what, f"cannot create a folder beside it: {exc}") from None
        atomic_write_text(tmp / "config.yaml", to_yaml(cfg))
        res = work(tmp)
        if out_dir.exists():
            out_dir.rmdir()
        tmp.rename(out_dir)
    except BaseException as exc:
        shutil.rmtree(tmp, ignore_errors=True)
        remove_created(created)
        if isinstance(exc, WriteError):  # name the file the user asked for, not the temporary
            raise WriteError(exc.what.replace(str(tmp), str(out_dir)),
                             exc.message + "; nothing was written") from None
        if isinstance(exc, OSError):  # the rename, a folder: the same one line as a write
            raise write_error(exc.filename or out_dir, exc) from None
        raise
    return res


@app.command()
def bench(
    out: Annotated[Path | None, typer.Option(help="Folder for bench.json")] = None,
    sim_seconds: Annotated[float, typer.Option(help="Simulated seconds of each loop bench")] = 10.0,
    sweep_trials: Annotated[int, typer.Option(
        help="Trials of the sweep-scaling bench (run on 1 job, then 2); 0 skips it")] = 8,
) -> None:
    """Benchmarks: closed loop (default scenario and flat ground: real-time factor, tick time
    and its split), replan times and objective throughput, sweep overhead and scaling."""
    from locoplan.experiment.bench_loop import bench_loop
    from locoplan.outdir import check_out_dir, make_dirs

    try:
        if sim_seconds <= 0:
            raise ConfigError(f"--sim-seconds {sim_seconds}", "expected a positive number")
        if sweep_trials < 0:
            raise ConfigError(f"--sweep-trials {sweep_trials}", "expected an integer >= 0")
        if out is not None:  # before minutes of benchmarking, not after
            check_out_dir(out, f"--out '{out}'")
        loop = bench_loop(sim_seconds, overrides=(), endless=False)
        flat = bench_loop(sim_seconds)
        res: dict = {
            "real_time_factor": loop["real_time_factor"],
            "real_time_factor_flat": flat["real_time_factor"],
            "tick_us_p50": loop["tick_us_p50"], "tick_us_p95": loop["tick_us_p95"],
            "tick_split_us": loop["split_us_per_tick"],
        }
        try:
            from locoplan.bench import bench_planners, sweep_scaling
            have_bench = True
        except ImportError:
            have_bench = False
        if have_bench:
            planners = bench_planners()
            c = planners["coupled"]
            res.update(objective_evals_per_s=c["objective_evals_per_s"],
                       replan_ms_p50=c["median_ms"], replan_ms_p95=c["p95_ms"],
                       evaluations_per_replan=c["evaluations_median"])
            if sweep_trials:
                res.update(sweep_scaling(sweep_trials))
            res["planners"] = planners
        res["closed_loop"] = {"default": loop, "flat": flat}
        if out is not None:
            make_dirs(out, f"--out '{out}'")
            from locoplan.outdir import atomic_write_text

            atomic_write_text(out / "bench.json", json.dumps(res, indent=2, default=float))
    except LocoplanError as exc:
        raise fail(exc) from None
    except KeyboardInterrupt as exc:
        raise interrupted(exc, "no bench.json was written") from None


def _register_experiment_commands() -> None:
    from locoplan.experiment.cli import report, sweep

    app.command()(sweep)
    app.command()(report)


_register_experiment_commands()


def main() -> None:
    raise_on_termination()  # SIGTERM (timeout, kill) unwinds like Ctrl-C: nothing half-written
    try:
        app()
    except LocoplanError as exc:  # errors raised outside a command's own handler
        typer.echo(f"error: {exc}", err=True)
        sys.exit(2)
    except OSError as exc:
        from locoplan.outdir import FULL, write_error

        if exc.errno not in FULL:
            raise
        # a full disk met outside the atomic writer (a folder, a lock file): one line too
        typer.echo(f"error: {write_error(exc.filename or 'a result file', exc)}", err=True)
        sys.exit(2)


if __name__ == "__main__":
    main()
