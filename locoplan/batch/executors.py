"""Run trials in isolated worker processes: locally (a pool of J at a time) or as Ray tasks.

Every attempt of every trial is its own process (:func:`run_isolated`), on both backends, so
that a trial that raises, segfaults, is killed by a signal or hangs past its timeout costs that
trial only. The processes are forked from a server (multiprocessing's ``forkserver``, one per
sweep process or Ray worker) that has already imported what the trials preload (for
locoplan's trial: MuJoCo, cma and the compiled planner kernels, see experiment/sweep.py): a
trial starts in milliseconds, not the seconds those imports take. When the
sweep dies the server exits and the kernel kills its trials (PR_SET_PDEATHSIG). The worker
writes its result to a file; the parent classifies the outcome:

=========  ==========================================================================
status     meaning
=========  ==========================================================================
ok         the trial function returned a record (its own ``reason``: reached_goal, ...)
error      the trial function raised (``error``: one line, ``traceback``: its tail)
crashed    the worker died by a signal (``signal``) or exited without a result
timeout    the worker ran past ``--timeout`` seconds and was killed
=========  ==========================================================================

A trial function may say what a sweep keeps of its trials (``sweep --keep``): ``fn.keep(cfg,
out_dir, result)`` writes those files (e.g. plan.json and pictures) and returns fields for the
record; ``fn.keep.files`` names them. The worker removes those files before every attempt (a
rerun leaves none of an earlier one's behind) and calls ``fn.keep`` after the trial when the
policy asks for it (:func:`wants_keep`); a keep that raises costs the files only
(``keep_error`` in the record), never the trial.
"""

from __future__ import annotations

import json
import os
import signal
import sys
import tempfile
import threading
import time
import traceback
from collections.abc import Callable, Generator, Sequence
from concurrent.futures import ThreadPoolExecutor, as_completed
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from locoplan.batch.status import Status
from locoplan.batch.store import ATTEMPT_PREFIX, SweepError, atomic_write_text, jsonable

RETRIED = (Status.ERROR, Status.CRASHED)
# A worker killed by one of these was interrupted with the sweep (Ctrl-C, kill of the process
# group): its trial is not finished and is not recorded, so that --resume runs it.
INTERRUPTS = ("SIGINT", "SIGTERM", "SIGHUP")
LOG_TAIL_BYTES = 64_000
TRACEBACK_LINES = 15
KEEP = ("failures", "all", "none")
"""``sweep --keep``: the trials whose kept files (``fn.keep``) are written (failures:
unsuccessful ones)."""
_FORK = None


def _fork_context(preload: Sequence[str] = ()):
    """The multiprocessing context whose processes fork from the preloaded server; its preload
    (the modules the server imports once for all trials) is fixed by the first call."""
    global _FORK
    if _FORK is None:
        import multiprocessing as mp

        ctx = mp.get_context("forkserver")
        ctx.set_forkserver_preload(list(preload))
        _FORK = ctx
    return _FORK


def start_fork_server(preload: Sequence[str] = ()) -> None:
    """Start the fork server now (it imports ``preload``, for a robot's trial a few seconds, in
    its own process) rather than at the first trial: a sweep calls it before composing and
    validating its grid, which then overlaps those imports. The server's preload is the first
    sweep's: a later sweep of this process whose trials want more imports them in each trial.
    Idempotent; the server exits with this process."""
    from multiprocessing import forkserver

    _fork_context(preload)
    forkserver.ensure_running()


def _forked_worker(spec: dict[str, Any], log_path: str, env: dict[str, str], cwd: str) -> None:
    """Body of a forked worker: the sweep's environment and working directory as they are now
    (the server holds those of its own start), its output into the trial's log, then
    :func:`worker_main`. Variables read only when a library is imported (e.g.
    OPENBLAS_NUM_THREADS) keep the server's values."""
    from multiprocessing import forkserver

    # A forked process holds the server's "alive" pipe (so that it could fork more itself):
    # closed, the server's life is the sweep's alone, and the worker's (PR_SET_PDEATHSIG) the
    # server's: a sweep killed by SIGKILL leaves no process behind.
    alive = getattr(forkserver._forkserver, "_forkserver_alive_fd", None)
    if alive is not None:
        os.close(alive)
        # a private attribute, absent from typeshed (read with getattr above)
        forkserver._forkserver._forkserver_alive_fd = None  # type: ignore[attr-defined]
    os.environ.clear()
    os.environ.update(env)
    os.chdir(cwd)
    fd = os.open(log_path, os.O_WRONLY | os.O_CREAT | os.O_APPEND, 0o644)
    for stream in (sys.stdout, sys.stderr):
        stream.flush()
    os.dup2(fd, 1)
    os.dup2(fd, 2)
    os.close(fd)
    sys.path[:0] = [p for p in spec["sys_path"] if p not in sys.path]
    worker_main(spec)
    sys.stdout.flush()
    sys.stderr.flush()


@dataclass(frozen=True)
class TrialTask:
    """Everything a worker needs to run one trial (picklable, for Ray)."""

    trial_id: str
    config_yaml: str
    out_dir: str
    trial_fn: str
    timeout_s: float | None = None
    retries: int = 0
    sys_path: tuple[str, ...] = ()
    keep: str = "none"  # one of KEEP
    preload: tuple[str, ...] = ()  # the fork server's preload, where it is not started yet (Ray)


@dataclass
class Outcome:
    """A finished trial: its record (status, reason, ... fields) and the tail of the worker log."""

    trial_id: str
    record: dict[str, Any]
    log: str = ""


@dataclass
class LiveProcesses:
    """The worker processes running now, so that an interrupted sweep can kill them and start
    no more (``stopped``)."""

    procs: set[Any] = field(default_factory=set)
    lock: threading.Lock = field(default_factory=threading.Lock)
    stopped: bool = False

    def start(self, preload: Sequence[str], target: Callable[..., None], *args: Any) -> Any:
        """Start a worker forked from the server (started with ``preload`` if it is not running
        yet) running target(*args) (a multiprocessing Process), or return None once
        :meth:`kill_all` has been called."""
        with self.lock:
            if self.stopped:
                return None
            p = _fork_context(preload).Process(target=target, args=args, daemon=False)
            p.start()
            self.procs.add(p)
            return p

    def discard(self, p: Any) -> None:
        with self.lock:
            self.procs.discard(p)

    def kill_all(self) -> None:
        with self.lock:
            self.stopped = True
            for p in self.procs:
                if p.exitcode is None:
                    p.kill()


def resolve_trial_fn(spec: str) -> Callable[..., Any]:
    """Import ``module:function`` or ``path/to/file.py:function``; SweepError if impossible."""
    mod_name, sep, fn_name = spec.rpartition(":")
    if not sep or not mod_name or not fn_name:
        raise SweepError(f"--trial-fn {spec}", "expected module:function or file.py:function")
    try:
        if mod_name.endswith(".py"):
            import importlib.util

            path = Path(mod_name).resolve()
            name = "locoplan_trial_" + path.stem
            sp = importlib.util.spec_from_file_location(name, path)
            if sp is None or sp.loader is None or not path.is_file():
                raise FileNotFoundError(f"no such file: {path}")
            module = importlib.util.module_from_spec(sp)
            sp.loader.exec_module(module)
        else:
            import importlib

            module = importlib.import_module(mod_name)
    except Exception as exc:  # noqa: BLE001 -- any import failure is the user's to see
        raise SweepError(f"--trial-fn {spec}",
                         f"cannot import: {type(exc).__name__}: {exc}") from None
    fn = getattr(module, fn_name, None)
    if not callable(fn):
        raise SweepError(f"--trial-fn {spec}", f"'{mod_name}' has no function '{fn_name}'")
    return fn


def wants_keep(policy: str, result: dict[str, Any]) -> bool:
    """Whether ``sweep --keep policy`` keeps the files of a trial that returned ``result``."""
    return policy == "all" or (policy == "failures" and not result.get("success"))


def _keep(fn: Callable[..., Any], policy: str, cfg: Any, out_dir: Path,
          result: dict[str, Any]) -> dict[str, Any]:
    """Run ``fn.keep`` if the policy keeps this trial; the fields it adds to the record."""
    keep = getattr(fn, "keep", None)
    if keep is None or not wants_keep(policy, result):
        return {}
    try:
        return dict(keep(cfg, out_dir, result) or {})
    except Exception as exc:  # noqa: BLE001 -- losing the pictures must not lose the trial
        return {"keep_error": " ".join(f"{type(exc).__name__}: {exc}".split())[:500]}


def _set_parent_death_signal(parent_pid: int) -> None:
    """On Linux, have the kernel SIGKILL this worker when its parent (the fork server, which
    exits with the sweep) dies: no orphaned trials."""
    if not sys.platform.startswith("linux"):
        return
    import ctypes

    try:
        ctypes.CDLL(None, use_errno=True).prctl(1, int(signal.SIGKILL))  # PR_SET_PDEATHSIG
    except (OSError, AttributeError):
        return
    if os.getppid() != parent_pid:
        os._exit(1)


def worker_main(spec: dict[str, Any]) -> None:
    """Entry point of a worker process: run the trial function, write its result file, exit."""
    import faulthandler

    _set_parent_death_signal(os.getppid())
    if signal.getsignal(signal.SIGINT) is not signal.SIG_IGN:  # ignored stays ignored (nohup, &)
        signal.signal(signal.SIGINT, signal.SIG_DFL)
    faulthandler.enable()
    from locoplan.config import load_yaml

    try:
        fn = resolve_trial_fn(spec["trial_fn"])
        cfg = load_yaml(spec["config"])
        out_dir = Path(spec["out_dir"])
        for name in getattr(getattr(fn, "keep", None), "files", ()):
            (out_dir / name).unlink(missing_ok=True)  # an earlier attempt's
        result = fn(cfg, out_dir)
        if not isinstance(result, dict):
            raise TypeError(f"trial function returned {type(result).__name__}, expected a dict")
        missing = [k for k in ("success", "reason") if k not in result]
        if missing:
            raise KeyError(f"trial function's result lacks {', '.join(missing)}")
        public = {k: v for k, v in result.items() if not str(k).startswith("_")}  # "_": in-memory
        public.update(_keep(fn, spec.get("keep", "none"), cfg, out_dir, result))
        out: dict[str, Any] = {"status": Status.OK, "result": public}
    except (Exception, SystemExit) as exc:  # noqa: BLE001 -- a trial that raises is recorded
        lines = traceback.format_exc().rstrip().splitlines()
        msg = " ".join(f"{type(exc).__name__}: {exc}".split())
        out = {"status": Status.ERROR, "error": msg,
               "traceback": "\n".join(lines[-TRACEBACK_LINES:])}
    atomic_write_text(Path(spec["result"]), json.dumps(jsonable(out), allow_nan=False))


def _tail(path: Path, n_bytes: int = LOG_TAIL_BYTES) -> str:
    try:
        with open(path, "rb") as f:
            f.seek(max(0, f.seek(0, os.SEEK_END) - n_bytes))
            return f.read().decode("utf-8", errors="replace")
    except OSError:
        return ""


def _classify(rc: int, timed_out: bool, result: dict | None, log: str,
              timeout_s: float | None) -> dict[str, Any]:
    lines = log.rstrip().splitlines()
    # faulthandler's headline ("Fatal Python error: Segmentation fault") above the stack it
    # dumps, which in a forked worker is deeper than the tail kept
    fatal = [ln for ln in lines[:-TRACEBACK_LINES] if ln.startswith("Fatal Python error")]
    log_tail = "\n".join(fatal[-1:] + lines[-TRACEBACK_LINES:])
    if timed_out:
        return {"status": Status.TIMEOUT, "success": False, "reason": Status.TIMEOUT,
                "error": f"killed after {timeout_s:g} s (--timeout)"}
    if rc == 0 and result and result.get("status") == Status.OK:
        return {**result["result"], "status": Status.OK}
    if rc == 0 and result and result.get("status") == Status.ERROR:
        return {"status": Status.ERROR, "success": False, "reason": Status.ERROR,
                "error": result.get("error", ""), "traceback": result.get("traceback", "")}
    if rc < 0:
        name = signal.Signals(-rc).name if -rc in signal.valid_signals() else str(-rc)
        return {"status": Status.CRASHED, "success": False, "reason": Status.CRASHED,
                "signal": name, "exit_code": rc, "error": f"worker died by signal {name}",
                "traceback": log_tail}
    return {"status": Status.CRASHED, "success": False, "reason": Status.CRASHED, "signal": None,
            "exit_code": rc, "error": f"worker exited with code {rc} without a result",
            "traceback": log_tail}


def run_isolated(task: TrialTask, live: LiveProcesses | None = None) -> Outcome:
    """Run one attempt of ``task`` in a fresh Python process; never raises for the trial's faults.

    The trial's artefact folder is ``task.out_dir`` when it exists where this runs, else a
    temporary one (a remote Ray node without the shared sweep directory). The attempt's own
    files (config, result, log) are in a temporary folder inside the trial's folder
    (:data:`ATTEMPT_PREFIX`), so that what a SIGKILLed sweep leaves behind is in the sweep's
    folder, where the resume removes it (store.clear_sweep_leftovers), not in the system's /tmp.
    """
    shared = Path(task.out_dir).is_dir()
    with tempfile.TemporaryDirectory(prefix=ATTEMPT_PREFIX,
                                     dir=task.out_dir if shared else None) as tmp_s:
        tmp = Path(tmp_s)
        out_dir = Path(task.out_dir) if shared else tmp / "out"
        out_dir.mkdir(exist_ok=True)
        atomic_write_text(tmp / "config.yaml", task.config_yaml)
        spec = {"trial_fn": task.trial_fn, "config": str(tmp / "config.yaml"),
                "out_dir": str(out_dir), "result": str(tmp / "result.json"),
                "sys_path": list(task.sys_path), "keep": task.keep}
        t0 = time.monotonic()
        timed_out = False
        live = live if live is not None else LiveProcesses()
        proc = live.start(task.preload, _forked_worker, spec, str(tmp / "log.txt"),
                          dict(os.environ), os.getcwd())
        if proc is None:
            return Outcome(task.trial_id, {"status": Status.INTERRUPTED})
        try:
            if not _wait_exit(proc, live, task.timeout_s):
                proc.kill()
                _wait_exit(proc, live, None)
                timed_out = True
            rc = int(proc.exitcode)
        finally:
            live.discard(proc)
            proc.close()
        elapsed = time.monotonic() - t0
        try:
            result = json.loads((tmp / "result.json").read_text(encoding="utf-8"))
        except (OSError, ValueError):
            result = None
        log_text = _tail(tmp / "log.txt")
    record = _classify(rc, timed_out, result, log_text, task.timeout_s)
    record["worker_s"] = round(elapsed, 3)
    return Outcome(task.trial_id, record, log_text)


def _wait_exit(proc: Any, live: LiveProcesses, timeout: float | None) -> bool:
    """Wait up to ``timeout`` [s] (None: no limit) for the worker to end; True if it has. Its
    exit status is then read under ``live.lock``, as :meth:`LiveProcesses.start` starts
    processes: ``Process.start()`` polls every child of this process, and two threads reading
    one fork-server child's status race, the loser setting exit code 255 over the real one
    (CPython gh-130895, gh-140867). Unguarded, 2 of 300 stand-in trials of a 4-job sweep on
    this loaded machine were recorded as crashed ("exited with code 255 without a result")."""
    from multiprocessing.connection import wait

    if not wait([proc.sentinel], timeout):
        return False
    with live.lock:
        proc.join()  # the status is there: read at once, by this thread alone
    return True


def run_with_retries(task: TrialTask, live: LiveProcesses | None = None) -> Outcome:
    """Run ``task``, again up to ``task.retries`` times while it ends as error or crashed."""
    for attempt in range(1, task.retries + 2):
        out = run_isolated(task, live)
        out.record["attempts"] = attempt
        if is_interrupted(out.record):
            out.record["status"] = Status.INTERRUPTED
        if out.record["status"] not in RETRIED:
            break
    return out


def is_interrupted(record: dict[str, Any]) -> bool:
    """Whether the attempt was cut short by the sweep's own interruption (not a trial outcome)."""
    return record.get("status") == Status.INTERRUPTED or (
        record.get("status") == Status.CRASHED and record.get("signal") in INTERRUPTS)


def iter_local(tasks: Sequence[TrialTask], jobs: int) -> Generator[Outcome, None, None]:
    """Run ``tasks`` with at most ``jobs`` worker processes at once; yield outcomes as they end."""
    live = LiveProcesses()
    pool = ThreadPoolExecutor(max_workers=max(1, jobs), thread_name_prefix="trial")
    try:
        futures = [pool.submit(run_with_retries, t, live) for t in tasks]
        for fut in as_completed(futures):
            yield fut.result()
    finally:
        pool.shutdown(wait=False, cancel_futures=True)
        live.kill_all()
        pool.shutdown(wait=True)  # the killed attempts' threads remove their temporary folders


def check_ray() -> None:
    """SweepError unless Ray can be imported (it is the optional extra ``locoplan[ray]``)."""
    import importlib.util

    if importlib.util.find_spec("ray") is None:
        raise SweepError("--backend ray", "Ray is not installed: pip install 'locoplan[ray]'")


def iter_ray(tasks: Sequence[TrialTask], jobs: int | None,
             address: str | None) -> Generator[Outcome, None, None]:
    """Run ``tasks`` as Ray tasks (1 CPU each; each still spawns its own worker process).

    Joins the cluster at ``address`` or starts a local Ray (``jobs`` CPUs); a Ray already
    initialised in this process is used as it is. At most ``jobs`` tasks are in flight when given.
    """
    if not tasks:
        return
    check_ray()
    import ray

    started = not ray.is_initialized()
    if started:
        if address:
            ray.init(address=address, include_dashboard=False)
        else:
            ray.init(num_cpus=jobs, include_dashboard=False)
    remote = ray.remote(num_cpus=1, max_retries=0)(run_with_retries)
    queue = list(tasks)
    limit = jobs or len(queue) or 1
    pending: dict[Any, TrialTask] = {}
    try:
        while queue or pending:
            while queue and len(pending) < limit:
                t = queue.pop(0)
                pending[remote.remote(t)] = t
            done, _ = ray.wait(list(pending), num_returns=1)
            t = pending.pop(done[0])
            try:
                out = ray.get(done[0])
            except Exception as exc:  # noqa: BLE001 -- a lost task or node is a crashed trial
                msg = " ".join(f"{type(exc).__name__}: {exc}".split())[:500]
                out = Outcome(t.trial_id, {"status": Status.CRASHED, "success": False,
                                           "reason": Status.CRASHED, "signal": None, "error": msg,
                                           "attempts": 1})
            yield out
    finally:
        for ref in pending:
            ray.cancel(ref, force=True)
        if started:
            ray.shutdown()
