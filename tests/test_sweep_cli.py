"""The ``sweep`` and ``report`` commands: exit codes, one-line errors, the failure summary."""

from __future__ import annotations

import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parent))
import sweep_trials as st

from locoplan.batch.grid import load_preset


@pytest.fixture
def configs(tmp_path, monkeypatch):
    root = st.make_config_tree(tmp_path / "configs")
    monkeypatch.setattr("locoplan.config.config_dirs", lambda: [root])
    return root


def test_bad_override_prints_one_line_and_exits_2_writing_nothing(configs, cli, tmp_path):
    out = tmp_path / "x"
    r = cli("sweep", "terrain=gap", "terrain.width=0.1,wide", "--name", "x", "--out", out,
            "--trial-fn", st.fn("fake"))
    assert r.exit_code == 2
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: override 'terrain.width=wide': ")
    assert not out.exists()


@pytest.mark.parametrize("args", [["--seeds", "0"], ["--jobs", "0"], ["--retry-failed"],
                                  ["--backend", "ray", "--trial-fn", "nomodule:fn"],
                                  ["--address", "auto"], ["--preset", "nosuch"],
                                  ["--timeout", "-5"], ["--timeout", "nan"],
                                  ["--timeout", "2147484"]])
def test_bad_options_exit_2(configs, cli, tmp_path, args):
    r = cli("sweep", "--name", "x", "--out", tmp_path / "x", *args)
    assert r.exit_code == 2 and r.stderr.startswith("error: ")
    assert not (tmp_path / "x").exists()


@pytest.mark.slow
def test_timeout_inf_is_no_limit_like_0(configs, cli, tmp_path):
    """Issue 11: --timeout inf (and any wait longer than poll's 2**31 - 1 ms) was a traceback."""
    import yaml

    for value in ("inf", "0"):
        out = tmp_path / f"t{value}"
        r = cli("sweep", "--name", "t", "--out", out, "--timeout", value,
                "--trial-fn", st.fn("fake"))
        assert r.exit_code == 0, r.output
        assert yaml.safe_load((out / "sweep.yaml").read_text())["timeout_s"] is None
        assert len(list(out.glob("*/trial.json"))) == 1
    r = cli("sweep", "--name", "t", "--out", tmp_path / "big", "--timeout", "1e12")
    assert r.stderr.strip().splitlines() == [
        "error: --timeout 1e+12: expected a positive number of seconds, at most 2147483 (24 "
        "days, the longest wait a worker's join can make; on the command line 0 or inf: no "
        "limit)"]


@pytest.mark.slow
def test_sweep_with_failed_trials_exits_1_and_lists_them(configs, cli, tmp_path):
    out = tmp_path / "f"
    r = cli("sweep", "terrain=gap", "--name", "f", "--seeds", "3", "--jobs", "2", "--out", out,
            "--trial-fn", st.fn("by_seed"))
    assert r.exit_code == 1, r.output
    assert "2 trials did not finish cleanly" in r.stderr
    listed = [ln.split() for ln in r.stderr.splitlines() if ln.startswith("  ")]
    assert [(w[0], w[2]) for w in listed] == [("error", "seed=1:"), ("crashed", "seed=2:")]
    assert "ValueError: boom at seed 1" in r.stderr and "died by signal SIGKILL" in r.stderr
    r = cli("report", out)
    assert r.exit_code == 0, r.output
    assert Path(r.stdout.strip()) == out / "report.md"
    r = cli("sweep", "terrain=gap", "--name", "f", "--seeds", "3", "--out", out,
            "--trial-fn", st.fn("by_seed"))
    assert r.exit_code == 2 and "--resume" in r.stderr  # refuses to overwrite


@pytest.mark.slow
def test_clean_sweep_exits_0(configs, cli, tmp_path):
    r = cli("sweep", "planner=coupled,decoupled", "--name", "ok", "--seeds", "2",
            "--out", tmp_path / "ok", "--trial-fn", st.fn("fake"))
    assert r.exit_code == 0, r.output
    assert "4 trials (0 already done, 4 run)" in r.stderr


@pytest.mark.slow
def test_an_output_folder_that_is_a_file_exits_2_writing_nothing(configs, cli, tmp_path):
    (tmp_path / "afile").write_text("keep me")
    for out in (tmp_path / "afile", tmp_path / "afile" / "sub"):
        r = cli("sweep", "planner=coupled,decoupled", "--name", "x", "--out", out,
                "--trial-fn", st.fn("fake"))
        assert r.exit_code == 2 and r.stderr.startswith(f"error: --out '{out}': expected a folder")
        assert len(r.stderr.strip().splitlines()) == 1
    r = cli("sweep", "planner=coupled", "--name", "ok", "--out", tmp_path / "ok",
            "--trial-fn", st.fn("fake"))
    assert r.exit_code == 0, r.output
    before = sorted(p.name for p in (tmp_path / "ok").iterdir())
    r = cli("report", tmp_path / "ok", "--out", tmp_path / "afile")
    assert r.exit_code == 2 and r.stderr.startswith(f"error: --out '{tmp_path / 'afile'}': ")
    assert (tmp_path / "afile").read_text() == "keep me"
    assert sorted(p.name for p in (tmp_path / "ok").iterdir()) == before


def test_report_of_an_empty_folder_creates_no_output_folder(cli, tmp_path):
    (tmp_path / "empty").mkdir()
    r = cli("report", tmp_path / "empty", "--out", tmp_path / "new")
    assert r.exit_code == 2 and not (tmp_path / "new").exists()


def test_report_of_a_folder_without_trials_exits_2(cli, tmp_path):
    r = cli("report", tmp_path)
    assert r.exit_code == 2 and r.stderr.startswith(f"error: {tmp_path}: ")


def test_presets_describe_the_two_sweeps_of_the_issue():
    paper, gaps = load_preset("paper"), load_preset("gaps")
    assert set(paper.overrides) == {"planner=coupled,decoupled", "terrain=stepping_stones"}
    assert paper.seeds == 50
    assert "terrain.gap_width=0.10,0.15,0.20,0.25,0.30" in gaps.overrides
    assert "terrain=gap" in gaps.overrides


@pytest.mark.slow
def test_a_second_writer_of_a_running_sweep_is_refused(configs, tmp_path):
    """--resume on a folder another sweep is writing right now: refused in one line (it had run
    every trial twice into the same folders); the lock goes with its holder."""
    from locoplan.batch import store
    from locoplan.batch.store import SweepError
    from locoplan.experiment.sweep import run_sweep

    out = tmp_path / "busy"
    held = store.lock_sweep(out)
    with pytest.raises(SweepError, match="is being written by another sweep right now"):
        run_sweep([], "busy", 1, out_dir=out, resume=True, trial_fn=st.fn("fake"))
    held.close()  # the holder ended: the folder is free again
    s = run_sweep([], "busy", 1, out_dir=out, resume=True, trial_fn=st.fn("fake"))
    assert s.ran == 1


def test_a_sweep_yaml_that_is_not_yaml_is_one_line(configs, cli, tmp_path):
    out = tmp_path / "broken"
    out.mkdir()
    (out / "sweep.yaml").write_text("name: [unclosed\n")
    r = cli("sweep", "--name", "broken", "--out", out, "--resume", "--trial-fn", st.fn("fake"))
    assert r.exit_code == 2
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and "sweep.yaml" in lines[0] and "it is not YAML" in lines[0]


def test_the_longest_timeout_a_worker_can_wait(configs, tmp_path):
    """MAX_TIMEOUT_S is the longest join a worker takes: a trial runs under it."""
    from locoplan.batch.sweep import MAX_TIMEOUT_S
    from locoplan.experiment.sweep import run_sweep

    s = run_sweep([], "t", 1, out_dir=tmp_path / "t", timeout_s=float(MAX_TIMEOUT_S),
                  trial_fn=st.fn("fake"))
    assert s.ran == 1 and not s.failures


@pytest.mark.parametrize("text, fault", [
    ("grid: 5\n", "'grid' is an integer, not a mapping"),
    ("grid:\n  swept: [1, 2]\n", "'grid.swept' is a list, not a mapping"),
    ("seeds: x\n", "'seeds' is a string, not an integer"),
    ("- a list\n", "a mapping, but it is a list"),
])
def test_a_sweep_yaml_of_the_wrong_shape_is_one_line(configs, cli, tmp_path, text, fault):
    """Valid YAML that is not what a sweep writes (a hand edit) was a traceback in report
    (AttributeError, ValueError) and in a resumed sweep."""
    out = tmp_path / "s"
    r = cli("sweep", "--name", "s", "--out", out, "--trial-fn", st.fn("fake"))
    assert r.exit_code == 0, r.output
    (out / "sweep.yaml").write_text(text)
    before = sorted(p.name for p in out.iterdir())
    for args in (["report", out],
                 ["sweep", "--name", "s", "--out", out, "--resume", "--trial-fn", st.fn("fake")]):
        r = cli(*args)
        assert r.exit_code == 2, r.output
        assert r.stderr.strip().splitlines() == [
            f"error: {out / 'sweep.yaml'}: expected the sweep.yaml a sweep writes: {fault}"]
    assert sorted(p.name for p in out.iterdir()) == before
