"""locoplan's trial wired into the batch engine (locoplan/batch/): the :class:`TrialRunner` of
experiment/trial.py and :func:`run_sweep`, the engine's with that runner (the ``sweep``
command's, the bench's and the tests')."""

from __future__ import annotations

import dataclasses
from collections.abc import Sequence
from typing import Any

from locoplan.batch import sweep as engine
from locoplan.batch.sweep import SweepSummary, TrialRunner

DEFAULT_TRIAL_FN = "locoplan.experiment.trial:run_trial"
TRIALS = TrialRunner(
    fn=DEFAULT_TRIAL_FN,
    # warm: the planner's modules and the compiled kernel loaded; locoplan.cli: what the
    # ``locoplan`` script imports, which multiprocessing reruns in every worker of a sweep
    # started from it, as ``__mp_main__``, about 40 ms of CPU each
    preload=("locoplan.experiment.trial", "locoplan.experiment.warm", "locoplan.cli"),
    # matplotlib for the kept trials' pictures: about 0.4 s of CPU to import, once instead of
    # in every kept trial
    preload_kept=("matplotlib.figure", "matplotlib.backends.backend_agg"),
    # an edited height map must run again (its sidecar's values are in the resolved config)
    file_keys=("terrain.path",),
    labels=(("planner", "planner.name"),),
    # every package whose release can move a trial's numbers (numba and llvmlite compile the
    # planner's objective; MuJoCo 4.2.0 moved trials against 4.1.0 at the last bits, and the
    # chaotic ones further)
    versions=("locoplan", "numpy", "scipy", "mujoco", "pin", "cma", "piqp", "numba", "llvmlite",
              "opencv-python-headless", "hydra-core", "omegaconf", "pandas", "ray"),
)
"""locoplan's trials: :func:`locoplan.experiment.trial.run_trial` (its ``validate`` and
``keep``), the fork server preloaded with the planner and MuJoCo, a terrain image's contents
in the trial's hash, the planner's name in every record."""


def run_sweep(overrides: Sequence[str], name: str, seeds: int, *,
              trial_fn: str = DEFAULT_TRIAL_FN, **options: Any) -> SweepSummary:
    """:func:`locoplan.batch.sweep.run_sweep` of :data:`TRIALS`, with ``trial_fn`` (``sweep
    --trial-fn``, module:function or file.py:function) the function run; ``options``: the
    engine's (out_dir, jobs, backend, resume, timeout_s, keep, ...)."""
    trials = dataclasses.replace(TRIALS, fn=trial_fn)
    return engine.run_sweep(overrides, name, seeds, trials=trials, **options)
