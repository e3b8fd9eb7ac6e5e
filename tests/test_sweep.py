"""The sweep: grid expansion, output files, isolation of failing trials, retries, backends.

Trials are the stand-ins of tests/sweep_trials.py (milliseconds each, or failing on purpose); the
configs are a tiny tree written to a temporary folder, so these tests depend on neither the real
trial nor the real configs.
"""

from __future__ import annotations

import csv
import hashlib
import json
import sys
from pathlib import Path

import pytest
import yaml

sys.path.insert(0, str(Path(__file__).resolve().parent))
import sweep_trials as st

from locoplan.batch.grid import expand_grid, merge_overrides
from locoplan.batch.store import SweepError
from locoplan.errors import ConfigError
from locoplan.experiment.sweep import run_sweep

GRID = ["planner=coupled,decoupled", "terrain=gap", "terrain.width=0.1,0.2"]


@pytest.fixture
def configs(tmp_path, monkeypatch):
    root = st.make_config_tree(tmp_path / "configs")
    monkeypatch.setattr("locoplan.config.config_dirs", lambda: [root])
    return root


def read_csv(path: Path) -> list[dict[str, str]]:
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def test_grid_is_the_cartesian_product_in_hydra_syntax():
    g = expand_grid(["planner=coupled,decoupled", "terrain=gap", "terrain.width=0.1,0.25",
                     "x='a,b',c", "+n=range(1,3)"])
    assert g.swept_keys == ("planner", "terrain.width", "x", "n")
    assert g.base_overrides == ("terrain=gap",)
    assert len(g.points) == 2 * 2 * 2 * 2
    assert g.points[0].overrides == ("planner=coupled", "terrain=gap", "terrain.width=0.1",
                                     "x='a,b'", "+n=1")
    assert g.points[-1].as_dict() == {"planner": "decoupled", "terrain.width": 0.25, "x": "c",
                                      "n": 2}
    assert isinstance(g.points[0].as_dict()["terrain.width"], float)


@pytest.mark.parametrize("bad", [["seed=1,2"], ["a=interval(0,1)"], ["a=1,2", "a=3"], ["a=[1,"]])
def test_grid_rejects_what_has_no_finite_grid(bad):
    with pytest.raises(ConfigError):
        expand_grid(bad)


def test_preset_overrides_are_replaced_by_command_line_keys():
    assert merge_overrides(["planner=a,b", "terrain=gap"], ["terrain=flat", "x=1"]) == [
        "planner=a,b", "terrain=flat", "x=1"]


@pytest.mark.slow
def test_sweep_writes_one_folder_per_trial_and_a_row_per_trial(configs, tmp_path):
    out = tmp_path / "s"
    s = run_sweep(GRID, "s", 3, out_dir=out, jobs=2, trial_fn=st.fn("fake"))
    assert (s.total, s.ran, s.resumed, s.ok) == (12, 12, 0, True)
    meta = yaml.safe_load((out / "sweep.yaml").read_text())
    assert meta["grid"]["swept"] == {"planner": ["coupled", "decoupled"],
                                     "terrain.width": [0.1, 0.2]}
    assert meta["base_config"]["terrain"] == {"name": "gap", "width": 0.25}
    assert "commit" in meta["git"] and meta["versions"]["omegaconf"]
    folders = sorted(p for p in out.iterdir() if p.is_dir())
    assert len(folders) == 12
    rows = {r["trial_id"]: r for r in read_csv(out / "trials.csv")}
    assert len(rows) == 12
    seen = set()
    for d in folders:
        cfg = yaml.safe_load((d / "config.yaml").read_text())
        rec = json.loads((d / "trial.json").read_text())
        text = yaml.safe_dump(cfg, sort_keys=True) + f"\nseed={cfg['seed']}\n"
        assert d.name.endswith("-" + hashlib.sha1(text.encode()).hexdigest()[:12])
        row = rows[rec["trial_id"]]
        assert row["planner"] == cfg["planner"]["name"]
        assert float(row["terrain.width"]) == cfg["terrain"]["width"]
        assert int(row["seed"]) == cfg["seed"]
        for k, v in rec.items():
            if k != "point":
                assert k in row and row[k] == str(v), k
        seen.add((cfg["planner"]["name"], cfg["terrain"]["width"], cfg["seed"]))
    assert seen == {(p, w, s) for p in ("coupled", "decoupled") for w in (0.1, 0.2)
                    for s in range(3)}
    assert next(iter(rows.values())).keys() >= {"n_replans", "planning_ms_p95", "status"}


@pytest.mark.slow  # a sweep of real worker processes, ~15 s
def test_every_kind_of_failure_is_recorded_and_the_sweep_goes_on(configs, tmp_path):
    out = tmp_path / "f"
    # The limit must hold a worker's start-up (imports) on a loaded machine: the trial meant
    # to end "ok" returns in milliseconds, the one meant to time out never returns.
    s = run_sweep(["terrain=gap"], "f", 6, out_dir=out, jobs=3, timeout_s=15.0,
                  trial_fn=st.fn("by_seed"))
    recs = {r["seed"]: r for r in (json.loads(p.read_text()) for p in out.glob("*/trial.json"))}
    assert sorted(recs) == list(range(6))
    assert recs[0]["status"] == "ok" and recs[0]["reason"] in ("reached_goal", *st.REASONS_FAIL)
    assert recs[1]["status"] == "error" and recs[1]["error"] == "ValueError: boom at seed 1"
    assert "raise ValueError" in recs[1]["traceback"]
    assert (recs[2]["status"], recs[2]["signal"]) == ("crashed", "SIGKILL")
    assert recs[3]["status"] == "timeout" and recs[3]["success"] is False
    assert (recs[4]["status"], recs[4]["signal"]) == ("crashed", "SIGSEGV")
    assert "Segmentation fault" in recs[4]["traceback"]  # faulthandler's report, from log.txt
    assert (recs[5]["status"], recs[5]["reason"]) == ("ok", "diverged")
    assert recs[5]["distance_m"] is None and recs[5]["mean_velocity_mps"] is None  # NaN, inf
    assert sorted(f.status for f in s.failures) == ["crashed", "crashed", "error", "timeout"]
    assert len(read_csv(out / "trials.csv")) == 6


@pytest.mark.slow
def test_retries_rerun_a_trial_that_raised(configs, tmp_path):
    once = run_sweep([], "r0", 1, out_dir=tmp_path / "r0", trial_fn=st.fn("flaky"))
    twice = run_sweep([], "r1", 1, out_dir=tmp_path / "r1", retries=1, trial_fn=st.fn("flaky"))
    r0 = json.loads(next((tmp_path / "r0").glob("*/trial.json")).read_text())
    r1 = json.loads(next((tmp_path / "r1").glob("*/trial.json")).read_text())
    assert (r0["status"], r0["attempts"], once.ok) == ("error", 1, False)
    assert (r1["status"], r1["attempts"], twice.ok) == ("ok", 2, True)


def test_bad_override_anywhere_in_the_grid_writes_nothing(configs, tmp_path):
    out = tmp_path / "bad"
    with pytest.raises(ConfigError):
        run_sweep(["terrain=gap", "terrain.width=0.1,wide"], "bad", 2, out_dir=out,
                  trial_fn=st.fn("fake"))
    with pytest.raises(ConfigError):
        run_sweep(["terrain=nosuch"], "bad", 2, out_dir=out, trial_fn=st.fn("fake"))
    with pytest.raises(SweepError):
        run_sweep([], "bad", 2, out_dir=out, trial_fn=st.fn("no_such_function"))
    assert not out.exists()


@pytest.mark.slow  # a sweep of real worker processes, ~15 s
def test_ray_backend_runs_and_isolates_trials(configs, tmp_path):
    pytest.importorskip("ray")
    out = tmp_path / "ray"
    s = run_sweep(["planner=coupled,decoupled"], "ray", 3, out_dir=out, jobs=2,
                  backend="ray", trial_fn=st.fn("by_seed"))
    recs = [json.loads(p.read_text()) for p in out.glob("*/trial.json")]
    status = sorted((r["planner"], r["seed"], r["status"]) for r in recs)
    assert status == [(p, s, k) for p in ("coupled", "decoupled")
                      for s, k in ((0, "ok"), (1, "error"), (2, "crashed"))]
    assert s.total == 6 and len(s.failures) == 4


def test_progress_counts_resumed_trials_successes_and_failures():
    import io
    import time

    from locoplan.batch.progress import Progress

    buf = io.StringIO()
    bar = Progress(total=10, resumed=2, resumed_successes=1, stream=buf, label="p")
    bar.started_s = time.monotonic() - 10.0  # 10 s ago
    for _ in range(2):
        bar.update({"status": "ok", "success": True})
    assert bar.seconds_left() == pytest.approx(10.0 / 2 * 6, abs=1.0)  # 6 trials to go
    for i in range(6):
        bar.update({"status": "error" if i == 0 else "ok", "success": i % 2 == 1})
    last = buf.getvalue().strip().splitlines()[-1]
    assert "10/10 trials" in last and "success 6/10" in last  # 1 resumed + 2 + 3
    assert "2 resumed" in last and "1 error/crashed/timeout" in last


def test_the_checks_count_is_erased_on_a_terminal_and_silent_for_a_small_grid():
    import io

    from locoplan.batch.progress import MIN_CHECK_POINTS, CheckProgress

    class Tty(io.StringIO):
        def isatty(self):
            return True

    buf = Tty()
    bar = CheckProgress(total=12, stream=buf)
    for _ in range(12):
        bar.update()
    bar.close()
    text = buf.getvalue()
    assert text.count("\r") == 13 and "12/12 points" in text
    assert text.endswith("\r\x1b[K")  # what follows (an error, the trials' bar) stands alone
    small = io.StringIO()
    bar = CheckProgress(total=MIN_CHECK_POINTS - 1, stream=small)
    for _ in range(MIN_CHECK_POINTS - 1):
        bar.update()
    bar.close()
    assert small.getvalue() == ""


@pytest.mark.slow  # 240 stand-in trials, ~20 s
def test_many_quick_trials_on_four_jobs_are_never_recorded_as_crashed(configs, tmp_path):
    """Each worker's exit status is read once (executors._wait_exit): with multiprocessing's
    fork server, a Process.start() in one thread polling a child another thread is joining made
    the loser record exit code 255, a finished trial as "crashed" (2 of 300 such trials on this
    project's loaded machine before the fix, 0 of 600 after; this test failed 1 run in 3 there
    without it). It can pass by chance without the fix, never fail with it."""
    import io

    from locoplan.batch import store

    out = tmp_path / "s"
    run_sweep(["planner=coupled,decoupled", "terrain.width=0.1,0.2,0.3"], "q", 40, out_dir=out,
              jobs=4, trial_fn=st.fn("fake"), progress=io.StringIO())
    recs = store.load_records(out)
    assert len(recs) == 240
    assert [r.get("error") for r in recs if r.get("status") != "ok"] == []
