"""The loop benchmark's bookkeeping (not its speed: nothing here depends on the machine's)."""

from __future__ import annotations

import subprocess
import sys

import pytest

from locoplan.experiment import bench_loop as bl
from locoplan.experiment.outcome import OutcomeMonitor


@pytest.mark.slow
def test_loop_bench_counts_every_tick_and_splits_it_into_its_parts():
    r = bl.bench_loop(1.5)  # flat ground, 1.5 s simulated (1 s of it standing)
    assert r["outcome"] == "timeout"  # walked the whole time (goal out of reach)
    # one tick per control period: 250 Hz x 1.5 s
    assert abs(r["ticks"] - r["sim_time_s"] * r["control_rate_hz"]) <= 1
    split = r["split_us_per_tick"]
    assert set(split) == {*bl.COMPONENTS, "planner", "other"}
    assert all(v >= 0 for v in split.values())
    assert split["physics"] > 0 and split["controller"] > 0 and split["planner"] > 0
    assert r["tick_us_p50"] <= r["tick_us_p95"]
    # the methods are unwrapped again afterwards
    assert "wrapper" not in OutcomeMonitor.check.__qualname__


@pytest.mark.slow
def test_bench_refuses_a_negative_sweep_size_in_one_line():
    r = subprocess.run([sys.executable, "-m", "locoplan.cli", "bench", "--sweep-trials", "-1"],
                       capture_output=True, text=True, timeout=300, check=False)
    assert r.returncode == 2
    assert r.stderr.strip().splitlines() == [
        "error: --sweep-trials -1: expected an integer >= 0"]


def test_sweep_overhead_is_the_wall_time_less_the_trials_and_their_pictures(monkeypatch):
    """The sweep bench's arithmetic on a stand-in sweep and clock: 1 job takes 20 s, 2 jobs
    10 s; 4 trials of 3 s each, 3 of them kept (0.5 s of pictures each); the first worker
    took 2 s more than its trial and pictures, the others 0.25 s."""
    from types import SimpleNamespace

    from locoplan import bench
    from locoplan.batch import store

    clock = SimpleNamespace(now=0.0)
    monkeypatch.setattr(bench, "time", SimpleNamespace(perf_counter=lambda: clock.now))

    keeps = []

    def fake_sweep(overrides, name, trials, *, out_dir, jobs, progress, keep):
        keeps.append(keep)
        for i in range(trials):
            rec = {"trial_id": f"{i:012x}", "status": "ok", "success": False,
                   "reason": "timeout", "wall_time_s": 3.0}
            rec["worker_s"] = 3.0 + (2.0 if i == 0 else 0.25)
            if i:
                rec["keep_ms"] = 500.0
                rec["worker_s"] += 0.5
            store.write_record(out_dir / f"s{i}-{i:012x}", rec)
        clock.now += 20.0 / jobs

    monkeypatch.setattr("locoplan.experiment.sweep.run_sweep", fake_sweep)
    r = bench.sweep_scaling(4, keep="failures")
    assert keeps == ["failures", "failures"]
    assert r["sweep_wall_s_1_job"] == 20.0 and r["sweep_wall_s_2_jobs"] == 10.0
    assert r["sweep_trial_wall_s"] == 12.0
    assert r["sweep_keep_s_per_trial"] == 1.5 / 4
    assert r["sweep_overhead_s_per_trial"] == (20.0 - 12.0 - 1.5) / 4
    assert r["sweep_speedup_2_jobs"] == 2.0
    assert r["sweep_worker_overhead_s_p50"] == 0.25
    assert r["sweep_startup_s"] == 20.0 - 12.0 - 1.5 - 4 * 0.25
