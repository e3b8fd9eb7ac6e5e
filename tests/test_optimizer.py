"""The CMA-ES wrapper (planning/optimizer.py): seeded, never worse than its start, and its three
speed-ups (cma's options evaluated once, cma imported without its optional modules, no archive
of sent solutions) change no number."""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest

from locoplan.planning import optimizer
from locoplan.planning.optimizer import CMASettings, minimize

SETTINGS = CMASettings(popsize=12, sigma0=1.0, max_iter=15, patience=8, tol_rel=1e-3)


def _quadratic(z):
    w = np.arange(1, z.shape[1] + 1)
    return ((z - 3.0) ** 2 * w).sum(axis=1)


def test_cma_reduces_a_quadratic_from_its_start_and_is_seeded():
    z0 = np.full(6, 5.0)
    a = minimize(_quadratic, z0, SETTINGS, seed=4, stds=np.linspace(0.5, 1.0, 6))
    b = minimize(_quadratic, z0, SETTINGS, seed=4, stds=np.linspace(0.5, 1.0, 6))
    c = minimize(_quadratic, z0, SETTINGS, seed=5, stds=np.linspace(0.5, 1.0, 6))
    f0 = float(_quadratic(z0[None])[0])
    assert a.f < 0.2 * f0  # CMA-ES, not the start, decides
    assert a.history[0] == (1, f0) and a.evaluations == 1 + a.iterations * SETTINGS.popsize
    np.testing.assert_array_equal(a.z, b.z)
    assert a.history == b.history
    assert not np.array_equal(a.z, c.z)


def test_cached_cma_options_give_the_same_search_as_fresh_ones():
    z0 = np.full(7, 4.0)
    stds = np.linspace(0.1, 1.0, 7)
    optimizer._EVALUATED_OPTIONS.clear()
    fresh = minimize(_quadratic, z0, SETTINGS, seed=11, stds=stds)
    assert optimizer._EVALUATED_OPTIONS  # the first start filled the cache
    cached = minimize(_quadratic, z0, SETTINGS, seed=11, stds=stds)
    np.testing.assert_array_equal(fresh.z, cached.z)
    assert fresh.history == cached.history
    # other per-variable steps with the cached options: as a fresh start with those steps
    other = minimize(_quadratic, z0, SETTINGS, seed=11, stds=stds[::-1])
    optimizer._EVALUATED_OPTIONS.clear()
    other_fresh = minimize(_quadratic, z0, SETTINGS, seed=11, stds=stds[::-1])
    np.testing.assert_array_equal(other.z, other_fresh.z)
    assert not np.array_equal(other.z, fresh.z)


@pytest.mark.slow
def test_cma_is_imported_without_scipy_stats_and_pyplot_which_stay_importable():
    code = ("import sys, locoplan.planning.optimizer as o;"
            "print('scipy.stats' in sys.modules, 'matplotlib.pyplot' in sys.modules);"
            "import scipy.stats, matplotlib; matplotlib.use('Agg'); import matplotlib.pyplot;"
            "print(scipy.stats.norm.cdf(0.0), o.cma.CMAEvolutionStrategy.__name__)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True).stdout.split()
    assert out == ["False", "False", "0.5", "CMAEvolutionStrategy"]


def _rotated_ellipsoid(z):
    # non-separable and ill-conditioned, with a wall of non-finite values (a diverged rollout)
    n = z.shape[1]
    q = np.linalg.qr(np.random.default_rng(0).normal(size=(n, n)))[0]
    y = (z - 4.0) @ q
    f = (y**2 * np.logspace(0, 3, n)).sum(axis=1)
    return np.where(z[:, 0] > 8.0, np.inf, f)


@pytest.mark.parametrize(("n", "popsize", "seed"), [(6, 12, 3), (26, 32, 7), (40, 64, 1)])
def test_no_archive_of_sent_solutions_gives_cmas_own_search(monkeypatch, n, popsize, seed):
    # ARCHIVE_SENT=True is cma's default path (each candidate's genotype looked up by its
    # bytes); without the archive tell must rebuild the very same genotypes
    settings = CMASettings(popsize=popsize, sigma0=1.0, max_iter=25, patience=25, tol_rel=1e-6)
    z0 = np.full(n, 5.0)
    stds = np.linspace(0.05, 1.0, n)
    runs = []
    for archive in (True, False):
        monkeypatch.setattr(optimizer, "ARCHIVE_SENT", archive)
        runs.append(minimize(_rotated_ellipsoid, z0, settings, seed=seed, stds=stds))
    ref, fast = runs
    assert ref.iterations == settings.max_iter  # the whole search compared, no early stop
    np.testing.assert_array_equal(fast.z, ref.z)
    assert fast.history == ref.history and fast.f == ref.f
    assert ref.f < 0.25 * ref.history[0][1]  # a search that moved, not two copies of z0
