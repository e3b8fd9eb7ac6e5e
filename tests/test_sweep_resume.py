"""Resume: a sweep killed at any moment loses nothing that finished and repeats nothing."""

from __future__ import annotations

import csv
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parent))
import sweep_trials as st

from locoplan.batch.report import trials_frame
from locoplan.batch.store import SweepError
from locoplan.experiment.sweep import run_sweep

GRID = ["planner=coupled,decoupled", "terrain=gap", "terrain.width=0.1,0.2"]
TIMING = ("worker_s",)  # the only columns allowed to differ between two runs of the same trial
KILLED_SWEEP = """
import sys
from pathlib import Path
sys.path[:0] = {paths!r}
import locoplan.config
locoplan.config.config_dirs = lambda: [Path({root!r})]
from locoplan.experiment.sweep import run_sweep
run_sweep({grid!r}, "k", {seeds}, out_dir=Path({out!r}), jobs=2, trial_fn={fn!r})
"""


@pytest.fixture
def configs(tmp_path, monkeypatch):
    root = st.make_config_tree(tmp_path / "configs")
    monkeypatch.setattr("locoplan.config.config_dirs", lambda: [root])
    return root


def started(log: Path) -> list[tuple[str, float, int]]:
    if not log.exists():
        return []
    return [(p, float(w), int(s)) for p, w, s in (ln.split() for ln in log.read_text().split("\n")
                                                  if ln)]


def finished(out: Path) -> dict[str, str]:
    return {p.parent.name: p.read_text() for p in out.glob("*/trial.json")}


def table(out: Path) -> list[dict[str, str]]:
    with open(out / "trials.csv", newline="") as f:
        rows = [{k: v for k, v in r.items() if k not in TIMING} for r in csv.DictReader(f)]
    return sorted(rows, key=lambda r: r["trial_id"])


@pytest.mark.slow
def test_resume_runs_only_the_missing_trials_and_a_new_point(configs, tmp_path, monkeypatch):
    out, log = tmp_path / "s", tmp_path / "log1"
    monkeypatch.setenv(st.ENV_LOG, str(log))
    run_sweep(GRID, "s", 2, out_dir=out, trial_fn=st.fn("fake"))
    before = finished(out)
    assert len(started(log)) == 8
    with pytest.raises(SweepError):  # an existing sweep is never overwritten silently
        run_sweep(GRID, "s", 2, out_dir=out, trial_fn=st.fn("fake"))
    log2 = tmp_path / "log2"
    monkeypatch.setenv(st.ENV_LOG, str(log2))
    grown = [*GRID[:2], "terrain.width=0.1,0.2,0.3"]  # one more point
    s = run_sweep(grown, "s", 2, out_dir=out, resume=True, trial_fn=st.fn("fake"))
    assert (s.total, s.resumed, s.ran) == (12, 8, 4)
    assert sorted(started(log2)) == sorted((p, 0.3, k) for p in ("coupled", "decoupled")
                                           for k in (0, 1))
    after = finished(out)
    assert {k: after[k] for k in before} == before  # finished trials untouched
    assert len(table(out)) == 12


@pytest.mark.slow
def test_failed_trials_are_kept_on_resume_unless_retry_failed(configs, tmp_path, monkeypatch):
    out = tmp_path / "f"
    run_sweep([], "f", 2, out_dir=out, trial_fn=st.fn("flaky"))  # seed 0 and 1 raise once
    s = run_sweep([], "f", 2, out_dir=out, resume=True, trial_fn=st.fn("flaky"))
    assert (s.ran, len(s.failures)) == (0, 2)
    s = run_sweep([], "f", 2, out_dir=out, resume=True, retry_failed=True,
                  trial_fn=st.fn("flaky"))
    assert (s.ran, s.ok) == (2, True)
    assert {json.loads(t)["status"] for t in finished(out).values()} == {"ok"}


@pytest.mark.slow  # kills a running sweep, ~6 s
def test_sweep_killed_with_its_process_group_resumes_to_the_same_numbers(configs, tmp_path,
                                                                         monkeypatch):
    out, log1, gate, tmp = tmp_path / "k", tmp_path / "log1", tmp_path / "gate", tmp_path / "tmp"
    tmp.mkdir()
    env = {**os.environ, st.ENV_LOG: str(log1), st.ENV_GATE: str(gate), st.ENV_GATE_SEED: "2",
           "TMPDIR": str(tmp)}
    grid = GRID[:2]  # 2 points x 4 seeds
    script = KILLED_SWEEP.format(paths=sys.path, root=str(configs), grid=grid, seeds=4,
                                 out=str(out), fn=st.fn("gated"))
    proc = subprocess.Popen([sys.executable, "-c", script], env=env, start_new_session=True,
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:  # seed-major order: seeds 0, 1 (4 trials) finish, then two gated trials are in flight
        gated_running = wait_for_gated(proc, out, log1)
    finally:
        os.killpg(proc.pid, signal.SIGKILL)
        proc.wait()
    assert len(gated_running) == 2
    done_before = finished(out)
    assert len(done_before) == 4 and all(json.loads(t)["status"] == "ok"
                                         for t in done_before.values())
    # trials.csv was current when the kill came (it had lagged up to 2 s of trials behind), and the
    # killed attempts' temporaries are in their trial folders, not in the system's temp folder
    assert len(table(out)) == 4
    assert [p.name for p in tmp.iterdir() if not p.name.startswith("pymp-")] == []
    assert len(list(out.glob("*/.attempt-*"))) == 2

    gate.write_text("open")
    log2 = tmp_path / "log2"
    monkeypatch.setenv(st.ENV_LOG, str(log2))
    monkeypatch.setenv(st.ENV_GATE, str(gate))
    monkeypatch.setenv(st.ENV_GATE_SEED, "2")
    s = run_sweep(grid, "k", 4, out_dir=out, resume=True, jobs=2, trial_fn=st.fn("gated"))
    assert (s.total, s.resumed, s.ran, s.ok) == (8, 4, 4, True)
    rerun = started(log2)
    assert sorted(rerun) == sorted((p, 0.25, k) for p in ("coupled", "decoupled")
                                   for k in (2, 3))  # exactly the unfinished ones, once each
    after = finished(out)
    assert {k: after[k] for k in done_before} == done_before
    assert list(out.glob("*/.*")) == []  # the resume removed the killed attempts' folders

    ref = tmp_path / "ref"  # the same sweep, never interrupted
    monkeypatch.delenv(st.ENV_LOG)
    run_sweep(grid, "ref", 4, out_dir=ref, jobs=2, trial_fn=st.fn("fake"))
    assert table(out) == table(ref)


def wait_for_gated(proc, out: Path, log: Path) -> list:
    """Poll until the 4 ungated trials are recorded (trial.json and trials.csv) and the 2 gated
    ones are running, or the sweep has ended; the gated trials seen running."""
    gated_running: list = []
    for _ in range(30_000):  # the 300 s are a guard against a sweep that never gets there
        gated_running = [t for t in started(log) if t[2] >= 2]
        csv_rows = len(table(out)) if (out / "trials.csv").exists() else 0
        if ((len(finished(out)) == 4 and csv_rows == 4 and len(gated_running) == 2)
                or proc.poll() is not None):
            break
        time.sleep(0.01)
    return gated_running


TERMINATED_SWEEP = """
import sys
from pathlib import Path
sys.path[:0] = {paths!r}
import locoplan.config
locoplan.config.config_dirs = lambda: [Path({root!r})]
sys.argv = ["locoplan", "sweep", *{grid!r}, "--seeds", "4", "--jobs", "2", "--out", {out!r},
            "--trial-fn", {fn!r}]
from locoplan.cli import main
main()
"""


@pytest.mark.slow  # kills a running sweep, ~6 s
def test_sweep_terminated_says_so_exits_143_and_leaves_a_current_table(configs, tmp_path):
    """SIGTERM to the sweep's process alone (kill PID, timeout): handled like Ctrl-C."""
    out, log, gate, tmp = tmp_path / "t", tmp_path / "log", tmp_path / "gate", tmp_path / "tmp"
    tmp.mkdir()
    env = {**os.environ, st.ENV_LOG: str(log), st.ENV_GATE: str(gate), st.ENV_GATE_SEED: "2",
           "TMPDIR": str(tmp)}
    script = TERMINATED_SWEEP.format(paths=sys.path, root=str(configs), grid=GRID[:2],
                                     out=str(out), fn=st.fn("gated"))
    proc = subprocess.Popen([sys.executable, "-c", script], env=env, start_new_session=True,
                            stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    try:
        assert len(wait_for_gated(proc, out, log)) == 2
        proc.send_signal(signal.SIGTERM)
        _, err = proc.communicate(timeout=120)
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait()
    assert proc.returncode == 128 + signal.SIGTERM
    last = err.strip().splitlines()[-1]
    assert last.startswith("interrupted (SIGTERM): finished trials are kept") and "--resume" in last
    assert "Traceback" not in err
    assert len(finished(out)) == 4 and len(table(out)) == 4
    assert list(out.glob("*/.*")) == []  # the gated attempts' folders removed by their finally
    assert [p.name for p in tmp.iterdir()] == []
    gate.write_text("open")
    s = run_sweep(GRID[:2], "t", 4, out_dir=out, resume=True, jobs=2, trial_fn=st.fn("gated"))
    assert (s.resumed, s.ran, s.ok) == (4, 4, True)


@pytest.mark.slow
def test_a_worker_terminated_with_the_sweep_is_left_for_resume(configs, tmp_path):
    out = tmp_path / "t"
    s = run_sweep([], "t", 1, out_dir=out, retries=2, trial_fn=st.fn("terminated"))
    assert (s.ran, s.pending, s.ok) == (1, 1, False)
    assert finished(out) == {}  # not recorded as crashed, not retried
    assert len(list(out.glob("*/config.yaml"))) == 1
    s = run_sweep([], "t", 1, out_dir=out, resume=True, trial_fn=st.fn("fake"))
    assert (s.resumed, s.ran, s.ok) == (0, 1, True)


RETRIED_SWEEP = """
import sys
from pathlib import Path
sys.path[:0] = {paths!r}
import locoplan.config
locoplan.config.config_dirs = lambda: [Path({root!r})]
from locoplan.experiment.sweep import run_sweep
run_sweep([], "r", 2, out_dir=Path({out!r}), jobs=2, resume=True, retry_failed=True,
          trial_fn={fn!r})
"""


@pytest.mark.slow  # kills a running sweep, ~5 s
def test_a_retry_killed_mid_trial_leaves_attempt_folders_the_next_resume_removes(configs,
                                                                               tmp_path):
    """SIGKILL while ``--retry-failed`` reruns two recorded trials: their folders hold a
    trial.json and the killed attempts' folders. The report counts each trial once and leaves
    the folders (a running sweep's would be live); the next --resume, which reruns neither,
    removes them, and the sweep's own half-written files."""
    out, log, gate = tmp_path / "r", tmp_path / "log", tmp_path / "gate"
    s = run_sweep([], "r", 2, out_dir=out, trial_fn=st.fn("raises"))
    assert [f.status for f in s.failures] == ["error", "error"]
    recorded = finished(out)
    env = {**os.environ, st.ENV_LOG: str(log), st.ENV_GATE: str(gate), st.ENV_GATE_SEED: "0"}
    script = RETRIED_SWEEP.format(paths=sys.path, root=str(configs), out=str(out),
                                  fn=st.fn("gated"))
    proc = subprocess.Popen([sys.executable, "-c", script], env=env, start_new_session=True,
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:  # both trials rerunning (logged by the gated trial, inside its attempt)
        for _ in range(30_000):  # the 300 s are a guard, not a timing
            if len(started(log)) == 2 or proc.poll() is not None:
                break
            time.sleep(0.01)
        assert len(started(log)) == 2
    finally:
        os.killpg(proc.pid, signal.SIGKILL)
        proc.wait()
    attempts = sorted(out.glob("*/.attempt-*"))
    assert len(attempts) == 2 and {p.parent for p in attempts} == {
        out / d for d in recorded}  # beside the trial.json of the run before
    assert finished(out) == recorded
    half = out / ".trials.csv.x1y2z3.tmp"  # what a SIGKILL inside the atomic writer leaves
    half.write_text("trial_id,st")
    beside = out / ".report.csv.a1b2c3.tmp"  # a report being written: not the sweep's to remove
    beside.write_text("")

    df, _ = trials_frame(out)
    assert sorted(df["trial_id"]) == sorted(json.loads(t)["trial_id"] for t in recorded.values())
    assert sorted(out.glob("*/.attempt-*")) == attempts  # the report removes nothing

    s = run_sweep([], "r", 2, out_dir=out, resume=True, trial_fn=st.fn("fake"))
    assert (s.total, s.resumed, s.ran, len(s.failures)) == (2, 2, 0, 2)
    assert list(out.glob("*/.*")) == [] and not half.exists()
    assert sorted(p.name for p in out.glob(".*")) == [".report.csv.a1b2c3.tmp", ".sweep.lock"]
    assert finished(out) == recorded and len(table(out)) == 2
