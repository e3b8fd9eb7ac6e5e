"""Stand-in trial functions and a tiny config tree for the sweep machinery's tests.

The subject under test is the sweep (grid, isolation, store, resume, report), not the walking
trial, so these trial functions return in milliseconds, or raise, crash, hang on purpose. Each is
referenced by the sweep as ``<this file>:<function>`` and imported inside the worker process.
"""

from __future__ import annotations

import os
import random
import signal
import time
from pathlib import Path
from typing import Any

from omegaconf import DictConfig

HERE = Path(__file__).resolve().parent
FILE = str(HERE / "sweep_trials.py")
REASONS_FAIL = ("fell", "stepped_in_gap", "timeout")
# Environment variables read by the stand-ins (set by the tests; inherited by the workers).
ENV_LOG = "LOCOPLAN_TEST_TRIAL_LOG"      # file: a line per trial start: <planner> <width> <seed>
ENV_GATE = "LOCOPLAN_TEST_GATE"          # file: gated trials wait until it exists
ENV_GATE_SEED = "LOCOPLAN_TEST_GATE_SEED"  # seeds >= this are gated


def fn(name: str) -> str:
    """The sweep's trial_fn spec for the stand-in ``name``."""
    return f"{FILE}:{name}"


CONFIG_FILES = {
    "config.yaml": "defaults:\n  - planner: coupled\n  - terrain: flat\n  - _self_\n"
                   "seed: 0\nsim:\n  max_time: 60.0\n",
    "planner/coupled.yaml": "name: coupled\nspeed: 0.12\n",
    "planner/decoupled.yaml": "name: decoupled\nspeed: 0.07\n",
    "terrain/flat.yaml": "name: flat\nwidth: 0.0\n",
    "terrain/gap.yaml": "name: gap\nwidth: 0.25\n",
}


def make_config_tree(root: Path) -> Path:
    """Write a tiny Hydra config tree (planner: coupled|decoupled, terrain: flat|gap) to root."""
    for rel, text in CONFIG_FILES.items():
        p = root / rel
        p.parent.mkdir(parents=True, exist_ok=True)
        p.write_text(text)
    return root


def _log_start(cfg: DictConfig) -> None:
    path = os.environ.get(ENV_LOG)
    if path:
        with open(path, "a") as f:
            f.write(f"{cfg.planner.name} {cfg.terrain.width} {cfg.seed}\n")


def fake(cfg: DictConfig, out_dir: Path | None = None) -> dict[str, Any]:
    """A deterministic fake outcome: a function of (planner, terrain width, seed) only."""
    _log_start(cfg)
    rng = random.Random(f"{cfg.planner.name}|{cfg.terrain.width}|{cfg.seed}")
    p_success = max(0.0, 0.9 - float(cfg.terrain.width)) * (1.0 if cfg.planner.name == "coupled"
                                                           else 0.7)
    success = rng.random() < p_success
    velocity = float(cfg.planner.speed) * (0.8 + 0.4 * rng.random())
    sim_time = 2.0 / velocity if success else 5.0 * rng.random()
    return {
        "success": success,
        "reason": "reached_goal" if success else rng.choice(REASONS_FAIL),
        "distance_m": 2.0 if success else round(velocity * sim_time, 6),
        "sim_time_s": sim_time,
        "mean_velocity_mps": velocity,
        "wall_time_s": 0.001,
        "real_time_factor": 1000.0 * sim_time,
        "planning_ms_p50": 10.0 + rng.random(),
        "planning_ms_p95": 20.0 + rng.random(),
        "seed": int(cfg.seed),
        "n_replans": rng.randint(1, 9),
    }


def terrain_echo(cfg: DictConfig, out_dir: Path | None = None) -> dict[str, Any]:
    """For sweeps over the real configs: succeeds at once, returning the terrain it was given."""
    return {"success": True, "reason": "reached_goal", "seed": int(cfg.seed),
            "terrain_path": cfg.terrain.get("path"), "z_max": cfg.terrain.get("z_max")}


def _no_negative_width(cfg: DictConfig) -> None:
    from locoplan.errors import ConfigError

    if float(cfg.terrain.width) < 0:
        raise ConfigError("terrain.width", f"expected a width >= 0, got {cfg.terrain.width}")


def checked(cfg: DictConfig, out_dir: Path | None = None) -> dict[str, Any]:
    """Like :func:`fake`, with input checks (``validate``) the sweep runs before any trial."""
    return fake(cfg, out_dir)


checked.validate = _no_negative_width  # type: ignore[attr-defined]


def raises(cfg: DictConfig, out_dir: Path | None = None) -> dict[str, Any]:
    raise ValueError(f"boom at seed {cfg.seed}")


def killed(cfg: DictConfig, out_dir: Path | None = None) -> dict[str, Any]:
    os.kill(os.getpid(), signal.SIGKILL)
    raise AssertionError("unreachable")


def terminated(cfg: DictConfig, out_dir: Path | None = None) -> dict[str, Any]:
    """Dies by SIGTERM, as the workers do when the sweep's process group is terminated."""
    os.kill(os.getpid(), signal.SIGTERM)
    time.sleep(60)
    raise AssertionError("unreachable")


def segfault(cfg: DictConfig, out_dir: Path | None = None) -> dict[str, Any]:
    import ctypes

    ctypes.string_at(0)
    raise AssertionError("unreachable")


def hangs(cfg: DictConfig, out_dir: Path | None = None) -> dict[str, Any]:
    while True:
        time.sleep(60)


def diverges(cfg: DictConfig, out_dir: Path | None = None) -> dict[str, Any]:
    """What run_trial returns when the simulation blows up: NaN numbers, reason diverged."""
    out = fake(cfg)
    return out | {"success": False, "reason": "diverged", "distance_m": float("nan"),
                  "mean_velocity_mps": float("inf")}


def _keep_files(cfg: DictConfig, out_dir: Path, result: dict[str, Any]) -> dict[str, Any]:
    """The stand-ins' ``keep``: writes its files (what the real one would draw, in words)."""
    for name in _keep_files.files:  # type: ignore[attr-defined]
        (Path(out_dir) / name).write_text(f"{result['reason']} seed {cfg.seed}\n")
    return {"keep_ms": 0.1}


_keep_files.files = ("plan.json", "trial.png")  # type: ignore[attr-defined]


def keeping(cfg: DictConfig, out_dir: Path | None = None) -> dict[str, Any]:
    """Like :func:`fake`, with a ``keep`` that writes plan.json and trial.png (sweep --keep)."""
    return fake(cfg, out_dir)


keeping.keep = _keep_files  # type: ignore[attr-defined]


def _keep_raises(cfg: DictConfig, out_dir: Path, result: dict[str, Any]) -> dict[str, Any]:
    raise RuntimeError("no pictures today")


def keep_fails(cfg: DictConfig, out_dir: Path | None = None) -> dict[str, Any]:
    """Like :func:`fake`, with a ``keep`` that raises."""
    return fake(cfg, out_dir)


keep_fails.keep = _keep_raises  # type: ignore[attr-defined]


BY_SEED = (fake, raises, killed, hangs, segfault, diverges)


def by_seed(cfg: DictConfig, out_dir: Path | None = None) -> dict[str, Any]:
    """Seed 0 ok, 1 raises, 2 SIGKILLs itself, 3 hangs, 4 segfaults, 5 diverges, then repeats."""
    return BY_SEED[int(cfg.seed) % len(BY_SEED)](cfg, out_dir)


def flaky(cfg: DictConfig, out_dir: Path | None = None) -> dict[str, Any]:
    """Raises on the first attempt (leaves a marker in its trial folder), succeeds after."""
    marker = Path(out_dir) / "flaky-marker"
    if not marker.exists():
        marker.write_text("attempted")
        raise RuntimeError("first attempt fails")
    return fake(cfg)


def gated(cfg: DictConfig, out_dir: Path | None = None) -> dict[str, Any]:
    """Like :func:`fake`, but seeds >= $LOCOPLAN_TEST_GATE_SEED wait for the $LOCOPLAN_TEST_GATE
    file first: a sweep can be killed while they are in flight."""
    gate = os.environ.get(ENV_GATE)
    if gate and int(cfg.seed) >= int(os.environ.get(ENV_GATE_SEED, "0")):
        _log_start(cfg)
        while not os.path.exists(gate):
            time.sleep(0.02)
        os.environ.pop(ENV_LOG, None)  # logged already
    return fake(cfg)


def cpu_second(cfg: DictConfig, out_dir: Path | None = None) -> dict[str, Any]:
    """About 1 s of single-core numpy work, then a fake outcome (for the throughput benchmark)."""
    import numpy as np

    a = np.random.default_rng(int(cfg.seed)).standard_normal(100_000)
    t0 = time.process_time()
    while time.process_time() - t0 < 1.0:  # elementwise only: one core, no BLAS threads
        a = np.sin(a) * 1.0001
    return fake(cfg)
