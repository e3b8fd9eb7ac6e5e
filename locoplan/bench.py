"""``locoplan bench``: replan time of each planner, and the cost reached against evaluations.

Replan time: a kinematic rollout (plan-only mode) over the default scenario (the authors'
stepping-stone field), every replan timed (median and 95th percentile [ms]). Objective
throughput: candidate evaluations a second of the compiled objective (planning/kernel.py) at the
shipped population size, and of its numpy reference. Cost against evaluations: from states of that
rollout, CMA-ES with a large budget, the best cost found after a given number of evaluations
(mean over the states). Warm start: the coupled planner with ``planner.warm_start=true``.
Set OPENBLAS_NUM_THREADS=1 to measure one core (BLAS threads slow cma's small eigen-solves).
"""

from __future__ import annotations

import json
import time
from dataclasses import replace
from pathlib import Path
from typing import Any

import numpy as np

from locoplan.batch.status import Status
from locoplan.config import compose_config
from locoplan.planning import kernel
from locoplan.planning.optimizer import minimize
from locoplan.planning.rollout import build, edge_clearance, rollout_plans

CHECKPOINTS = (50, 100, 200, 400, 800, 1600, 3200)


def _replan_stats(overrides: list[str]) -> tuple[dict[str, Any], list]:
    cfg = compose_config(overrides)
    plans, cm = rollout_plans(cfg)
    ms = np.array([p.planning_ms for p in plans])
    fh = np.array([p.current.foothold[:2] for p in plans if p.current.foothold is not None])
    clear = edge_clearance(cm.heightmap, fh[:, 0], fh[:, 1])
    last = plans[-1].current
    stats = {
        "replans": len(plans),
        "median_ms": float(np.median(ms)),
        "p95_ms": float(np.percentile(ms, 95)),
        "mean_cost": float(np.mean([p.cost for p in plans])),
        "velocity": float(last.end()[0][0] / last.t_end),
        "min_edge_clearance": float(clear.min()),
        "evaluations_median": float(np.median([p.info["evaluations"] for p in plans])),
    }
    return stats, plans


def _cost_vs_evaluations(overrides: list[str], plans: list, n_states: int = 6) -> dict[int, float]:
    """Mean best cost after each checkpoint of evaluations, from n_states rollout states."""
    cfg = compose_config(overrides)
    _, _, _, planner, _, _ = build(cfg)
    picks = np.linspace(1, len(plans) - 1, n_states).astype(int)
    curves = []
    settings = replace(planner.settings, patience=10**6,
                       max_iter=max(CHECKPOINTS) // planner.settings.popsize + 1)
    for k in picks:
        state = replace(plans[k - 1].next_state(), lateral_ref=float(cfg.terrain.start[1]))
        pb = planner.problem(state, first=False)  # mid-course: the CoP is continuous
        kp = planner.kernel_problem(pb)

        def objective(z, pb=pb, kp=kp):
            u, excess = pb.layout.unscale(z, pb.u0)
            return kernel.objective(u, excess, kp)[0]

        res = minimize(objective, pb.layout.scale(pb.u0), settings, 0, planner.stds(pb.layout))
        ev = np.array([h[0] for h in res.history])
        f = np.array([h[1] for h in res.history])
        curves.append([f[ev <= c][-1] for c in CHECKPOINTS])
    return {c: float(v) for c, v in zip(CHECKPOINTS, np.mean(curves, axis=0), strict=True)}


def objective_throughput(overrides: list[str], plans: list, seconds: float = 1.0
                         ) -> dict[str, float]:
    """Candidate evaluations a second [1/s] of the compiled objective and of the numpy
    reference, one population of the shipped size at a time, from a mid-course state (CPU
    time of this process, so a loaded machine does not change it much)."""
    cfg = compose_config(overrides)
    _, _, _, planner, _, _ = build(cfg)
    state = replace(plans[len(plans) // 2 - 1].next_state(),
                    lateral_ref=float(cfg.terrain.start[1]))
    pb = planner.problem(state, first=False)  # mid-course: the CoP is continuous
    kp = planner.kernel_problem(pb)
    P = planner.settings.popsize
    rng = np.random.default_rng(0)
    z = pb.layout.scale(pb.u0) + rng.normal(0.0, 1.0, (P, pb.layout.n_free))
    u, excess = pb.layout.unscale(z, pb.u0)
    out = {}
    for name, f in (("compiled", lambda: kernel.objective(u, excess, kp)),
                    ("numpy", lambda: planner.evaluate(u, pb, excess))):
        f()
        n, t0 = 0, time.process_time()
        while time.process_time() - t0 < seconds:
            f()
            n += 1
        out[name] = n * P / (time.process_time() - t0)
    return out


SWEEP_TRIAL = ("terrain=flat", "sim.max_time=3.0")
"""The trials of the sweep bench: real trials (planner, controller, MuJoCo), 2 s of walking."""


def sweep_scaling(trials: int = 8, overrides: tuple[str, ...] = SWEEP_TRIAL,
                  keep: str = "none") -> dict[str, float]:
    """A real sweep of ``trials`` trials run with 1 job and with 2, one after the other.

    sweep_overhead_s_per_trial: (the 1-job sweep's wall time less the trials' own wall times,
    as run_trial measured them, and less the time their workers spent drawing the pictures
    ``--keep`` keeps, as keep_ms measured it) per trial [s]: composing and validating the
    grid, the fork server's start, process start, writing the trial's files and record.
    sweep_keep_s_per_trial: that picture time per trial [s]; 0 with the bench's default
    ``keep="none"`` (these short trials end without reaching the goal: ``--keep failures``
    would draw every one).
    sweep_worker_overhead_s_p50: the median over the trials of a worker's time (worker_s, from
    its start to its end as the sweep saw them) less the trial's wall time and pictures [s]:
    what each further trial costs; the median leaves out the first trial's wait for the fork
    server. sweep_startup_s: the rest of the overhead, paid once a sweep [s] (the parent's
    imports, composition and validation, the fork server's start where it is not overlapped).
    sweep_speedup_2_jobs: the 1-job wall time over the 2-job one (2 at most on 2 free cores).
    """
    import io
    import shutil
    import tempfile

    from locoplan.batch import store
    from locoplan.experiment.sweep import run_sweep

    out: dict[str, float] = {}
    root = Path(tempfile.mkdtemp(prefix="locoplan-bench-"))
    try:
        for jobs in (1, 2):
            folder = root / f"jobs{jobs}"
            t0 = time.perf_counter()
            # keep="none": the sweep's own machinery; pictures are output a user asks for
            # (--keep), measured apart as sweep_keep_s_per_trial when kept
            run_sweep(list(overrides), f"bench{jobs}", trials, out_dir=folder, jobs=jobs,
                      progress=io.StringIO(), keep=keep)
            wall = time.perf_counter() - t0
            recs = store.load_records(folder)
            if len(recs) != trials or any(r.get("status") != Status.OK for r in recs):
                raise RuntimeError(f"sweep bench: {len(recs)} of {trials} trials ok in {folder}")
            out[f"sweep_wall_s_{jobs}_job{'s' if jobs > 1 else ''}"] = wall
            if jobs == 1:
                trial_wall = sum(float(r["wall_time_s"]) for r in recs)
                keep_s = sum(float(r.get("keep_ms", 0.0)) for r in recs) / 1e3
                out["sweep_trial_wall_s"] = trial_wall
                out["sweep_keep_s_per_trial"] = keep_s / trials
                out["sweep_overhead_s_per_trial"] = (wall - trial_wall - keep_s) / trials
                per = [float(r["worker_s"]) - float(r["wall_time_s"])
                       - float(r.get("keep_ms", 0.0)) / 1e3 for r in recs]
                out["sweep_worker_overhead_s_p50"] = float(np.median(per))
                out["sweep_startup_s"] = (wall - trial_wall - keep_s
                                          - trials * out["sweep_worker_overhead_s_p50"])
        out["sweep_speedup_2_jobs"] = out["sweep_wall_s_1_job"] / out["sweep_wall_s_2_jobs"]
    finally:
        shutil.rmtree(root, ignore_errors=True)
    print(f"sweep of {trials} trials: {out['sweep_wall_s_1_job']:.1f} s on 1 job, "
          f"{out['sweep_wall_s_2_jobs']:.1f} s on 2 ({out['sweep_speedup_2_jobs']:.2f}x); "
          f"overhead {out['sweep_overhead_s_per_trial']:.2f} s per trial "
          f"(and {out['sweep_keep_s_per_trial']:.2f} s of pictures): "
          f"{out['sweep_worker_overhead_s_p50']:.2f} s a trial (median) and "
          f"{out['sweep_startup_s']:.1f} s once")
    return out


def bench_planners(out_dir: str | Path | None = None, terrain: str = "paper_stones",
                   seed: int = 0) -> dict[str, Any]:
    """Run the benchmark, print a table, write bench.json into out_dir (if given)."""
    runs = {
        "coupled": ["planner=coupled"],
        "coupled_warm": ["planner=coupled", "planner.warm_start=true"],
        "decoupled": ["planner=decoupled"],
    }
    result: dict[str, Any] = {}
    for name, ov in runs.items():
        ov = [f"terrain={terrain}", f"seed={seed}", *ov]
        stats, plans = _replan_stats(ov)
        if name != "coupled_warm":
            stats["cost_vs_evaluations"] = _cost_vs_evaluations(ov, plans)
        if name == "coupled":
            thr = objective_throughput(ov, plans)
            stats["objective_evals_per_s"] = thr["compiled"]
            stats["objective_evals_per_s_numpy"] = thr["numpy"]
        result[name] = stats
    head = f"{'planner':<14}{'median ms':>10}{'p95 ms':>9}{'evals':>7}{'mean cost':>11}"
    head += f"{'v [m/s]':>9}{'clear [m]':>10}"
    print(head)
    for name, s in result.items():
        print(f"{name:<14}{s['median_ms']:>10.1f}{s['p95_ms']:>9.1f}"
              f"{s['evaluations_median']:>7.0f}{s['mean_cost']:>11.2f}{s['velocity']:>9.3f}"
              f"{s['min_edge_clearance']:>10.3f}")
    c = result["coupled"]
    print(f"objective: {c['objective_evals_per_s']:.0f} evaluations/s compiled, "
          f"{c['objective_evals_per_s_numpy']:.0f} numpy (population {c['evaluations_median']:.0f}"
          " evaluations per replan, median)")
    print("best cost after N evaluations (mean over states):")
    print(f"{'planner':<14}" + "".join(f"{c:>9}" for c in CHECKPOINTS))
    for name, s in result.items():
        if "cost_vs_evaluations" in s:
            print(f"{name:<14}" + "".join(f"{v:>9.2f}" for v in s["cost_vs_evaluations"].values()))
    if out_dir is not None:
        out = Path(out_dir)
        out.mkdir(parents=True, exist_ok=True)
        from locoplan.outdir import atomic_write_text

        atomic_write_text(out / "bench.json", json.dumps(result, indent=1))
    return result
