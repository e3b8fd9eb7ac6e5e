"""The loop benchmark's bookkeeping (not its speed: nothing here depends on the machine's)."""

from __future__ import annotations

import subprocess
import sys

from locoplan.experiment import bench_loop as bl
from locoplan.experiment.outcome import OutcomeMonitor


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


def test_bench_refuses_a_negative_sweep_size_in_one_line():
    r = subprocess.run([sys.executable, "-m", "locoplan.cli", "bench", "--sweep-trials", "-1"],
                       capture_output=True, text=True, timeout=300, check=False)
    assert r.returncode == 2
    assert r.stderr.strip().splitlines() == [
        "error: --sweep-trials -1: expected an integer >= 0"]
