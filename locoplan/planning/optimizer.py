"""CMA-ES (the ``cma`` package, ask/tell) over variables scaled to [0, 10], on a time budget.

The objective takes the whole population at once, (P, n) -> (P,). Random draws come from a
numpy Generator seeded by the caller (cma's own option ``seed`` would reseed numpy's global
state): same seed, same result. Stopping: an iteration cap, or no relative improvement of the
best value by more than ``tol_rel`` over ``patience`` iterations (cma's own tolfun looks back
10 + 30 n / popsize iterations, longer than our whole budget).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray


def _import_cma():
    """``import cma`` without the optional modules it tries at import time and locoplan never
    uses: scipy.stats (for cma's surrogate models' Kendall tau; cma falls back to its own) and
    matplotlib.pyplot (for cma's plotting). They made ``import cma`` take 1.4 s of a trial
    process's start (issue 12); blocked, cma imports in a fraction of that. matplotlib itself
    is blocked too (its package, which ``from matplotlib import pyplot`` imports before failing
    on pyplot, was 0.18 s of the sweep's fork server's start). Modules already imported are
    left alone, and the block is lifted at once: a later ``import scipy.stats`` or ``import
    matplotlib.pyplot`` works as usual."""
    import sys
    import warnings

    blocked = [m for m in ("scipy.stats", "matplotlib", "matplotlib.pyplot")
               if m not in sys.modules]
    for m in blocked:
        sys.modules[m] = None  # type: ignore[assignment]  # makes ``import m`` raise ImportError
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # cma warns that it could not import matplotlib
            import cma
    finally:
        for m in blocked:
            if sys.modules.get(m, 0) is None:
                del sys.modules[m]
    return cma


cma = _import_cma()
cma_es = cma.evolution_strategy  # its module switch archive_sent_solutions (see ARCHIVE_SENT)

NONFINITE_COST = 1e30
"""Objective value given to a candidate whose cost is NaN or infinite."""


@dataclass(frozen=True)
class CMASettings:
    """popsize: candidates per iteration; sigma0: initial step [scaled units, box = 10];
    max_iter: iteration cap; patience, tol_rel: stall rule; diagonal: diagonal covariance only
    (cheaper per iteration)."""

    popsize: int = 16
    sigma0: float = 1.5
    max_iter: int = 40
    patience: int = 8
    tol_rel: float = 1e-3
    diagonal: bool = False


@dataclass
class Result:
    """Best point z (n,) [scaled], its value, the evaluation count, the iteration count and the
    history of (evaluations, best value so far) after each iteration."""

    z: NDArray
    f: float
    evaluations: int
    iterations: int
    history: list[tuple[int, float]] = field(default_factory=list)


_EVALUATED_OPTIONS: dict[tuple, dict] = {}
"""cma's options as its first start evaluated them, per (dimension, settings): passed back as
values, a start skips cma's evaluation of their default expressions (3-4 ms a replan; the same
numbers, tests/test_optimizer.py). Only the seeded sampler and the per-variable steps change."""


ARCHIVE_SENT = False
"""Whether cma keeps its archive of sent solutions (``cma.evolution_strategy.
archive_sent_solutions``): it maps each candidate ``ask`` returned, by the hash of its bytes,
back to its genotype for ``tell``. Here the genotype is the candidate itself (no bounds, scaling
or transformation: cma's GenoPheno is the identity, asserted), so ``tell`` computes the same
numbers without it; the archive hashed every candidate about five times a generation (86 782
key calls over the 43 replans of the default plan-only rollout). True: cma's default path, the
test's reference."""


def _strategy(z0: NDArray, sigma0: float, opts: dict):
    """cma.CMAEvolutionStrategy(z0, sigma0, opts), with the archive of sent solutions as
    :data:`ARCHIVE_SENT` says (cma reads the module switch when a strategy starts: it is set for
    that call only, then restored)."""
    keep = cma_es.archive_sent_solutions
    cma_es.archive_sent_solutions = ARCHIVE_SENT
    try:
        es = cma.CMAEvolutionStrategy(z0, sigma0, opts)
    finally:
        cma_es.archive_sent_solutions = keep
    assert es.gp.isidentity, "the candidates must be the genotypes (see ARCHIVE_SENT)"
    return es


def minimize(
    objective: Callable[[NDArray], NDArray],
    z0: NDArray,
    settings: CMASettings,
    seed: int,
    stds: NDArray | None = None,
) -> Result:
    """Minimize ``objective`` from the mean ``z0`` (n,) with CMA-ES; returns the best seen.

    stds (n,): per-variable multipliers of sigma0 (cma's CMA_stds). z0 itself is evaluated
    first, so the result is never worse than the initial guess.
    """
    z0 = np.asarray(z0, dtype=float)
    draw = np.random.default_rng(seed)
    opts = {
        "popsize": settings.popsize,
        "seed": np.nan,  # do not touch numpy's global state; draws come from `draw`
        "randn": lambda *shape: draw.standard_normal(shape),
        "verbose": -9,
        "verb_log": 0,
        "verb_disp": 0,
        "maxiter": settings.max_iter,
        "tolflatfitness": 10**6,  # plateaus of the cost map are normal; the stall rule decides
        "CMA_diagonal": bool(settings.diagonal),
    }
    key = (len(z0), settings)
    if key in _EVALUATED_OPTIONS:  # cma evaluates and checks its ~100 options at every start
        opts = {**_EVALUATED_OPTIONS[key], "randn": opts["randn"]}
    if stds is not None:
        opts["CMA_stds"] = list(np.asarray(stds, dtype=float))
    es = _strategy(z0, settings.sigma0, opts)
    if key not in _EVALUATED_OPTIONS:
        _EVALUATED_OPTIONS[key] = {k: v for k, v in es.opts.items()
                                   if k not in ("randn", "CMA_stds")}
    best_z = z0.copy()
    best_f = float(objective(z0[None, :])[0])
    evals = 1
    history = [(evals, best_f)]
    stall_ref, stall_it = best_f, 0
    it = 0
    while it < settings.max_iter:
        X = np.asarray(es.ask())
        f = np.asarray(objective(X), dtype=float)
        f = np.where(np.isfinite(f), f, NONFINITE_COST)  # a diverged rollout ranks last
        i = int(np.argmin(f))
        cand = X[i].copy()  # before tell, which takes the rows themselves as the genotypes
        try:
            # without the archive, check_points=False: no repair of the candidates it finds
            # in no archive (all), as the archive returned each genotype unrepaired
            es.tell(list(X), f.tolist(), check_points=None if ARCHIVE_SENT else False)
        except (AssertionError, FloatingPointError, np.linalg.LinAlgError):
            break  # cma's covariance degenerated (its own asserts): keep the best so far
        it += 1
        evals += len(X)
        if f[i] < best_f:
            best_f, best_z = float(f[i]), cand
        history.append((evals, best_f))
        if best_f < stall_ref - settings.tol_rel * max(abs(stall_ref), 1e-9):
            stall_ref, stall_it = best_f, it
        elif it - stall_it >= settings.patience:
            break
    return Result(z=best_z, f=best_f, evaluations=evals, iterations=it, history=history)
