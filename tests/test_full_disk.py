"""A full disk (issue 11): plan, sweep and report give one line naming the file, exit 2, and
leave no 0-byte, truncated or temporary result files. The full disk is simulated
(full_disk.py: files are created but take no data, as on a full filesystem) and, for the atomic
writer itself, real: the kernel's ENOSPC from /dev/full."""

from __future__ import annotations

import errno
import io
import os
import subprocess
import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parent))
import full_disk
import sweep_trials as st

from locoplan import outdir
from locoplan.errors import WriteError
from locoplan.experiment.report import write_report
from locoplan.experiment.sweep import run_sweep

NO_SPACE = os.strerror(errno.ENOSPC)  # "No space left on device"


def leftovers(root: Path) -> list[str]:
    """0-byte files (but a sweep's lock file, empty by design) and temporaries under root."""
    return sorted(str(p.relative_to(root)) for p in root.rglob("*") if p.is_file() and (
        (p.stat().st_size == 0 and p.name != ".sweep.lock") or p.name.endswith(".tmp")))


@pytest.fixture
def full():
    """full(folder, only=""): from now on ``folder`` is full (for names containing ``only``)
    until full.undo() or the test's end."""
    mp = pytest.MonkeyPatch()

    def make(folder: Path, only: str = "") -> None:
        opener = full_disk.full_open(folder, only)
        mp.setattr("builtins.open", opener)
        mp.setattr("io.open", opener)

    make.undo = mp.undo
    yield make
    mp.undo()


@pytest.mark.skipif(not Path("/dev/full").exists(), reason="needs /dev/full")
def test_the_atomic_writer_on_a_real_enospc_keeps_the_old_file_and_no_temporary(tmp_path,
                                                                                monkeypatch):
    path = tmp_path / "trial.json"
    path.write_text("old")
    real_fdopen = os.fdopen

    def fdopen_dev_full(fd, *args, **kwargs):  # the temporary's data goes to /dev/full
        os.close(fd)
        return real_fdopen(os.open("/dev/full", os.O_WRONLY), *args, **kwargs)

    monkeypatch.setattr(os, "fdopen", fdopen_dev_full)
    with pytest.raises(WriteError) as exc:
        outdir.atomic_write_text(path, "new" * 10_000)
    assert exc.value.what == str(path) and NO_SPACE in exc.value.message
    assert path.read_text() == "old"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["trial.json"]


def test_the_atomic_writer_fsyncs_before_it_renames(tmp_path, monkeypatch):
    calls = []
    real_fsync, real_replace = os.fsync, os.replace
    monkeypatch.setattr(os, "fsync", lambda fd: (calls.append("fsync"), real_fsync(fd))[1])
    monkeypatch.setattr(os, "replace",
                        lambda a, b: (calls.append("replace"), real_replace(a, b))[1])
    from locoplan.planning import plan_io  # the second writer, which had no fsync

    plan_io.write_plan_json(tmp_path / "plan.json", [])
    outdir.write_npz(tmp_path / "a.npz", x=[1, 2])
    assert calls == ["fsync", "replace"] * 2


@pytest.mark.slow
@pytest.mark.parametrize("name", ["config.yaml", "trajectory.npz", "trial.png"])
def test_plan_on_a_full_disk_is_one_line_exit_2_and_writes_nothing(tmp_path, name):
    disk = tmp_path / "disk"
    disk.mkdir()
    out = disk / "run"
    script = full_disk.script(disk, "plan", "terrain=flat", "planner=nominal", "sim.max_time=2",
                              "--out", out, only=name)
    r = subprocess.run([sys.executable, "-c", script], cwd=tmp_path, capture_output=True,
                       text=True, timeout=600, check=False)
    assert r.returncode == 2, r.stderr
    (line,) = r.stderr.strip().splitlines()  # was a traceback and exit 1
    assert line.startswith(f"error: {out / name}: cannot write the file: {NO_SPACE}")
    assert list(disk.iterdir()) == []  # no out folder, no hidden .run.tmp


@pytest.fixture
def configs(tmp_path, monkeypatch):
    root = st.make_config_tree(tmp_path / "configs")
    monkeypatch.setattr("locoplan.config.config_dirs", lambda: [root])
    return root


@pytest.mark.slow
@pytest.mark.parametrize("name", ["sweep.yaml", "config.yaml", "trial.json", "trials.csv"])
def test_a_sweep_on_a_full_disk_names_the_file_and_resumes_when_there_is_room(
        configs, tmp_path, full, name):
    out = tmp_path / "s"
    grid = ["planner=coupled,decoupled"]
    full(out, name)
    with pytest.raises(WriteError) as exc:
        run_sweep(grid, "s", 2, out_dir=out, jobs=2, trial_fn=st.fn("fake"))
    full.undo()  # room again
    assert exc.value.what.startswith(str(out)) and exc.value.what.endswith(name)
    assert NO_SPACE in exc.value.message
    assert leftovers(tmp_path) == []
    s = run_sweep(grid, "s", 2, out_dir=out, jobs=2, resume=True, trial_fn=st.fn("fake"))
    assert (s.total, s.ok) == (4, True)


@pytest.mark.slow
@pytest.mark.parametrize("name", ["report.csv", "plot_", "report.md"])
def test_a_report_on_a_full_disk_names_the_file_and_leaves_no_broken_one(configs, tmp_path,
                                                                        full, name):
    sweep = tmp_path / "s"
    run_sweep(["planner=coupled,decoupled"], "s", 3, out_dir=sweep, trial_fn=st.fn("fake"))
    out = tmp_path / "rep"
    full(out, name)
    with pytest.raises(WriteError) as exc:
        write_report(sweep, out)
    assert Path(exc.value.what).parent == out and Path(exc.value.what).name.startswith(name)
    assert NO_SPACE in exc.value.message
    assert leftovers(tmp_path) == []
    assert not (out / "report.md").exists()


def test_the_cli_says_a_full_disk_in_one_line_outside_the_writer_too(tmp_path, monkeypatch,
                                                                     capsys):
    """An ENOSPC from a folder or lock file, not a result file, still is one line, exit 2."""
    from locoplan import cli

    def no_room(*args, **kwargs):
        raise OSError(errno.ENOSPC, NO_SPACE, str(tmp_path / "x"))

    monkeypatch.setattr(cli, "app", no_room)
    with pytest.raises(SystemExit) as exc:
        cli.main()
    assert exc.value.code == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert err == [(f"error: {tmp_path / 'x'}: cannot write the file: {NO_SPACE}; free some "
                    "space (or write elsewhere with --out), then run again")]


def test_write_npz_is_np_savez_compressed(tmp_path):
    import numpy as np

    rng = np.random.default_rng(0)
    arrays = {"a": rng.normal(size=(50, 3)), "legs": np.array(["lf", "rf"])}
    outdir.write_npz(tmp_path / "a.npz", **arrays)
    buf = io.BytesIO()
    np.savez_compressed(buf, **arrays)
    got, ref = np.load(tmp_path / "a.npz"), np.load(io.BytesIO(buf.getvalue()))
    assert got.files == ref.files and all(np.array_equal(got[k], ref[k]) for k in ref.files)
