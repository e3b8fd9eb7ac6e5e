"""`locoplan plan` as a user runs it: a subprocess, its exit code, its files."""

import json
import subprocess
import sys
import time

import numpy as np
import pytest


def _plan(*args, cwd):
    return subprocess.run(
        [sys.executable, "-m", "locoplan.cli", "plan", *args],
        cwd=cwd, capture_output=True, text=True, timeout=600, check=False,
    )


@pytest.mark.slow  # locoplan plan in subprocesses, 3-6 s
def test_trial_writes_its_files(tmp_path):
    out = tmp_path / "run"
    r = _plan("terrain=flat", "planner=nominal", "seed=3", "sim.max_time=4", "--out", str(out),
              cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    assert len(r.stdout.strip().splitlines()) == 1  # a one-line summary
    for f in ("config.yaml", "trial.json", "trajectory.npz", "plan.json", "terrain.png",
              "trial.png", "side.png"):
        assert (out / f).is_file(), f
    res = json.loads((out / "trial.json").read_text())
    for key in ("success", "reason", "distance_m", "sim_time_s", "mean_velocity_mps",
                "wall_time_s", "real_time_factor", "planning_ms_p50", "planning_ms_p95", "seed",
                "foothold_in_hole", "foothold_in_hole_at", "plan_violation_max",
                "infeasible_replans"):
        assert key in res
    # the nominal planner's plans carry no cost terms: nothing to price (NaN, null in JSON)
    assert res["plan_violation_max"] is None and res["infeasible_replans"] is None
    assert res["foothold_in_hole"] == 0 and res["foothold_in_hole_at"] == []
    assert res["seed"] == 3 and res["reason"] == "timeout"  # 4 s is too short to reach 3 m
    # the printed time is the walking time, the one mean_velocity_mps is over (no 1 s settle)
    walking = res["sim_time_s"] - 1.0
    assert f"{res['distance_m']:.2f} m in {walking:.1f} s of walking" in r.stdout
    assert res["distance_m"] / walking == pytest.approx(res["mean_velocity_mps"])
    traj = np.load(out / "trajectory.npz")
    n = len(traj["time"])
    assert n > 100 and traj["joint_pos"].shape == (n, 12) and traj["foot_contacts"].shape == (n, 4)
    # the trajectory's own numbers give the reported distance
    assert traj["com"][-1, 0] - traj["com"][0, 0] == pytest.approx(res["distance_m"], abs=0.02)
    plan = json.loads((out / "plan.json").read_text())
    assert plan["footholds"] and {"leg", "x", "y", "z", "t"} <= set(plan["footholds"][0])
    assert len(plan["planning_ms"]) == res["replans"]
    _check_plan_schema(plan)


PLAN_KEYS = {"footholds", "planning_ms", "phases", "com", "cop"}
PHASE_KEYS = {"index", "swing_leg", "t_start", "duration", "cop0", "cop_shift", "com0", "height",
              "cost"}


def _check_plan_schema(plan: dict, extra: frozenset = frozenset()) -> None:
    """plan.json's one schema (planning/plan_io.py), as a trial and --no-sim both write it;
    the sampled CoM path starts each phase at the phase's own com0."""
    assert set(plan) == PLAN_KEYS | extra
    assert all(set(ph) == PHASE_KEYS for ph in plan["phases"])
    starts = {round(t, 9): (x, y) for t, x, y in plan["com"]}
    for ph in plan["phases"]:
        assert starts[round(ph["t_start"], 9)] == pytest.approx(ph["com0"], abs=1e-9)


@pytest.mark.parametrize("args, needle", [
    (["terrain=nowhere"], "terrain=nowhere"),
    (["gait.velocity=fast"], "gait.velocity=fast"),
    (["no_such_key=1"], "no_such_key"),
    (["terrain=image", "terrain.path=missing.png"], "missing.png"),
    (["terrain=flat", "terrain.resolution=0"], "resolution"),
    (["seed=1.5"], "override 'seed=1.5': expected a seed: an integer >= 0"),  # was truncated
    (["seed=-1"], "override 'seed=-1': expected a seed: an integer >= 0"),  # was a traceback
    (["terrain.seed=-1"], "terrain.seed"),
    (["terrain=image", "terrain.path=/tmp/héight.png"],  # was Hydra's lexer error, no hint
     ("""override 'terrain.path=/tmp/héight.png': token recognition error at: 'é'; Hydra """
      """reads 'é' only in a quoted value: write 'terrain.path="/tmp/héight.png"'""")),
    (["terrain=flat", "terrain.gap_width=0.3"],
     "override 'terrain.gap_width=0.3': terrain 'flat' has no key 'gap_width'"),
])
@pytest.mark.slow
def test_bad_input_is_one_line_exit_2_nothing_written(tmp_path, args, needle):
    out = tmp_path / "run"
    r = _plan(*args, "--out", str(out), cwd=tmp_path)
    assert r.returncode == 2
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error:") and needle in lines[0]
    assert "Traceback" not in r.stderr
    assert not out.exists()
    assert list(tmp_path.iterdir()) == []  # no results/ folder, no temporary left behind


@pytest.mark.slow  # locoplan plan in subprocesses, 3-6 s
def test_same_seed_same_numbers(tmp_path):
    a = _plan("terrain=flat", "planner=nominal", "sim.max_time=2", "--out", str(tmp_path / "a"),
              cwd=tmp_path)
    b = _plan("terrain=flat", "planner=nominal", "sim.max_time=2", "--out", str(tmp_path / "b"),
              cwd=tmp_path)
    assert a.returncode == b.returncode == 0
    ta, tb = np.load(tmp_path / "a" / "trajectory.npz"), np.load(tmp_path / "b" / "trajectory.npz")
    np.testing.assert_array_equal(ta["joint_pos"], tb["joint_pos"])


@pytest.mark.slow
@pytest.mark.parametrize("command", [["plan", "terrain=flat", "sim.max_time=1"],
                                     ["plan", "terrain=flat", "--no-sim"],
                                     ["bench", "--sim-seconds", "1"]])
@pytest.mark.parametrize("where", ["afile", "afile/sub"])
def test_an_output_folder_that_cannot_be_one_is_one_line_exit_2(tmp_path, command, where):
    (tmp_path / "afile").write_text("keep me")
    r = subprocess.run([sys.executable, "-m", "locoplan.cli", *command, "--out", where],
                       cwd=tmp_path, capture_output=True, text=True, timeout=600, check=False)
    assert r.returncode == 2, r.stderr
    lines = r.stderr.strip().splitlines()
    assert lines == [f"error: --out '{where}': expected a folder, but "
                     + ("it is an existing file" if where == "afile" else "'afile' is a file")]
    assert [p.name for p in tmp_path.iterdir()] == ["afile"]
    assert (tmp_path / "afile").read_text() == "keep me"


@pytest.mark.slow
def test_a_failed_trial_leaves_no_output_parents_behind(tmp_path):
    r = _plan("terrain=flat", "terrain.resolution=0", "--out", "a/b/run", cwd=tmp_path)
    assert r.returncode == 2
    assert list(tmp_path.iterdir()) == []


@pytest.mark.slow  # locoplan plan in subprocesses, 3-6 s
def test_no_sim_writes_the_plan_and_counts_its_footholds(tmp_path):
    r = _plan("terrain=flat", "--no-sim", "--out", "run", cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    assert sorted(p.name for p in (tmp_path / "run").iterdir()) == [
        "config.yaml", "plan.json", "plan.png"]
    plan = json.loads((tmp_path / "run" / "plan.json").read_text())
    _check_plan_schema(plan, frozenset({"summary", "edge_clearance"}))
    n = len(plan["footholds"])
    assert n > 0
    assert r.stdout.strip().startswith(f"planned {n} footholds, reached: true (")  # it said 0
    assert r.stdout.strip().endswith(") -> run") and r.stderr == ""


@pytest.mark.slow
def test_no_sim_plan_with_footholds_in_a_gap_is_not_reached_and_warns(tmp_path):
    """The nominal planner ignores the terrain: on the 25 cm gap (x 0.80-1.05 m) some of its
    footholds land on the gap floor. The CoM still passes the goal, but the plan is not reached,
    plan.json lists them, and stderr warns once."""
    r = _plan("terrain=gap", "planner=nominal", "--no-sim", "--out", "run", cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    rec = json.loads((tmp_path / "run" / "plan.json").read_text())
    in_gap = [f for f in rec["footholds"] if 0.8 - 1e-6 < f["x"] < 1.05 - 1e-6]
    assert in_gap, "the scenario should put a nominal foothold in the gap"
    s = rec["summary"]
    assert s["reached"] is False and "in a hole" in s["detail"]
    assert s["foothold_in_hole"] == len(in_gap)
    assert s["foothold_in_hole_at"][0][:2] == pytest.approx([in_gap[0]["x"], in_gap[0]["y"]],
                                                            abs=1e-3)
    assert "reached: false" in r.stdout
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith(f"warning: {len(in_gap)} planned foothold")


@pytest.mark.parametrize("command", [[], ["plan"], ["sweep"], ["report"], ["bench"]])
def test_dash_h_is_help_on_every_command(command):
    from typer.testing import CliRunner

    from locoplan.cli import app

    r = CliRunner().invoke(app, [*command, "-h"])
    assert r.exit_code == 0 and "Usage:" in r.output and "--help" in r.output


TERMINATED_PLAN = """
import os, signal, sys, time
import locoplan.experiment.trial as trial

# Ctrl-C as a terminal delivers it: a shell starts background jobs (CI's, nohup's) with SIGINT
# ignored, and Python then installs no KeyboardInterrupt handler
signal.signal(signal.SIGINT, signal.default_int_handler)

def run_trial(cfg, out_dir, scenario=None):  # half-way through writing the trial's files
    (out_dir / "trajectory.npz").write_bytes(b"half")
    os.kill(os.getpid(), signal.SIGTERM)  # what `timeout` sends
    time.sleep(60)

trial.run_trial = run_trial
sys.argv = ["locoplan", "plan", "terrain=flat", "--out", sys.argv[1]]
from locoplan.cli import main
main()
"""


@pytest.mark.slow
@pytest.mark.parametrize("sig", ["SIGTERM", "SIGINT"])
def test_a_plan_terminated_says_so_exits_128_plus_signal_and_leaves_nothing(tmp_path, sig):
    out = tmp_path / "deep" / "run"
    script = TERMINATED_PLAN.replace("SIGTERM)", f"{sig})")
    r = subprocess.run([sys.executable, "-c", script, str(out)], cwd=tmp_path,
                       capture_output=True, text=True, timeout=600, check=False)
    code = {"SIGTERM": 143, "SIGINT": 130}[sig]
    assert r.returncode == code, r.stderr
    lines = r.stderr.strip().splitlines()
    assert lines == [f"interrupted ({sig}): the trial was not finished and nothing was written"]
    assert list(tmp_path.iterdir()) == []  # no out, no hidden .run.tmp, no parents made for it


KILLED_PLAN = """
import sys, time
import locoplan.experiment.trial as trial

def run_trial(cfg, out_dir, scenario=None):  # half-way through writing the trial's files
    (out_dir / "trajectory.npz").write_bytes(b"half")
    (out_dir / "killed-here").write_text("")
    time.sleep(600)

trial.run_trial = run_trial
sys.argv = ["locoplan", "plan", "terrain=flat", "--out", sys.argv[1]]
from locoplan.cli import main
main()
"""


def _wait_for(pattern: str, folder, proc) -> list:
    """The files matching ``pattern`` in ``folder`` once there is one (the 600 s are a guard
    against a run that never gets there, not a timing)."""
    for _ in range(60_000):
        found = list(folder.glob(pattern))
        if found or proc.poll() is not None:
            return found
        time.sleep(0.01)
    return []


@pytest.mark.slow  # two plans in subprocesses, ~10 s
def test_a_plan_killed_by_sigkill_leaves_a_hidden_folder_the_next_run_removes(tmp_path):
    import socket

    out, host = tmp_path / "run", socket.gethostname()
    killed = subprocess.Popen([sys.executable, "-c", KILLED_PLAN, str(out)], cwd=tmp_path,
                              stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:
        assert _wait_for(".run.tmp-*/killed-here", tmp_path, killed)
    finally:
        killed.kill()  # SIGKILL: no finally of the plan's runs
        killed.wait()
    stale = tmp_path / f".run.tmp-{host}-{killed.pid}"
    assert [p.name for p in tmp_path.iterdir()] == [stale.name]  # what SIGKILL leaves
    assert (stale / "trajectory.npz").read_bytes() == b"half"
    # beside it, staging folders that are not the killed run's: a running process's (this
    # test's sleeping child), another host's, another output folder's
    alive = subprocess.Popen([sys.executable, "-c", "import time; time.sleep(600)"])
    others = [tmp_path / f".run.tmp-{host}-{alive.pid}",
              tmp_path / f".run.tmp-elsewhere-{killed.pid}",
              tmp_path / f".other.tmp-{host}-{killed.pid}"]
    try:
        for p in others:
            p.mkdir()
        r = _plan("terrain=flat", "planner=nominal", "sim.max_time=2", "--out", str(out),
                  cwd=tmp_path)
        assert r.returncode == 0, r.stderr
        assert sorted(p.name for p in tmp_path.iterdir()) == sorted(
            ["run", *(p.name for p in others)])  # the stale one gone, the others kept
        assert json.loads((out / "trial.json").read_text())["reason"] == "timeout"
        assert (out / "trajectory.npz").read_bytes() != b"half"
    finally:
        alive.kill()
        alive.wait()


TERMINATED_REPORT = """
import os, signal, sys
import locoplan.experiment.report as report

def write_report(sweep_dir, out=None):
    os.kill(os.getpid(), signal.SIGTERM)

report.write_report = write_report
sys.argv = ["locoplan", "report", sys.argv[1]]
from locoplan.cli import main
main()
"""


@pytest.mark.slow
def test_a_report_terminated_says_so_and_exits_143(tmp_path):
    """Not click's "Aborted!" and exit 1: the same line and code as plan and sweep."""
    r = subprocess.run([sys.executable, "-c", TERMINATED_REPORT, str(tmp_path)], cwd=tmp_path,
                       capture_output=True, text=True, timeout=600, check=False)
    assert r.returncode == 143, r.stderr
    assert r.stderr.strip().splitlines() == [
        "interrupted (SIGTERM): the report is not finished; run the same command again"]


def test_summary_says_no_replan_for_a_trial_that_ended_while_settling(tmp_path):
    # a fall during the standing settle ends a trial before its first replan: no median to print
    from locoplan.cli import _summary

    res = {"reason": "fell", "distance_m": -0.02, "sim_time_s": 0.4, "mean_velocity_mps": 0.0,
           "seed": 0, "planning_ms_p50": float("nan"), "real_time_factor": 1.6}
    line = _summary(res, tmp_path, settle_time=1.0)
    assert "no replan" in line and "nan" not in line
    assert "0.0 s of walking" in line  # the walking time is never negative
    line = _summary({**res, "planning_ms_p50": 41.26}, tmp_path, settle_time=1.0)
    assert "replan p50 41.3 ms" in line and "no replan" not in line
