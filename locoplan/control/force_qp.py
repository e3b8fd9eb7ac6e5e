"""The contact-force QP of the seed's equation 7, solved with piqp.

    f* = argmin_f (A f - b)^T S (A f - b) + f^T W f
         s.t. f inside a linearized friction cone at each stance foot, fz_min <= n.f <= fz_max

A (6, 3n) maps the stance feet's contact forces [N] (force the ground exerts on the foot, world
frame) to the net force [N] and moment [N m] about the CoM; b (6,) is the desired wrench.
Building the problem (build_force_qp) is separate from solving it (ForceQP.solve).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import piqp
from numpy.typing import NDArray


def skew(v: NDArray) -> NDArray:
    return np.array([[0.0, -v[2], v[1]], [v[2], 0.0, -v[0]], [-v[1], v[0], 0.0]])


def wrench_matrix(feet: NDArray, com: NDArray) -> NDArray:
    """A (6, 3n): [sum f; sum (p_i - c) x f_i] for feet (n, 3) [m] about com (3,) [m]."""
    n = len(feet)
    A = np.zeros((6, 3 * n))
    for i, p in enumerate(feet):
        A[0:3, 3 * i:3 * i + 3] = np.eye(3)
        A[3:6, 3 * i:3 * i + 3] = skew(np.asarray(p) - com)
    return A


def tangent_basis(normals: NDArray) -> tuple[NDArray, NDArray]:
    """Unit tangents t1, t2 (n, 3) orthogonal to unit normals (n, 3), right-handed (t1, t2, n)."""
    nrm = np.atleast_2d(normals)
    nx, ny, nz = nrm[:, 0], nrm[:, 1], nrm[:, 2]
    use_x = np.abs(nx) < 0.9
    # t1 = n x e_x = (0, nz, -ny) where n is not near e_x, else n x e_y = (-nz, 0, nx).
    t1 = np.where(use_x[:, None], np.stack([0 * nx, nz, -ny], 1), np.stack([-nz, 0 * nx, nx], 1))
    t1 /= np.sqrt((t1 * t1).sum(axis=1, keepdims=True))
    t2 = np.stack(
        [ny * t1[:, 2] - nz * t1[:, 1], nz * t1[:, 0] - nx * t1[:, 2],
         nx * t1[:, 1] - ny * t1[:, 0]],
        1,
    )
    return t1, t2


@dataclass(frozen=True)
class ForceQPProblem:
    """piqp's form: min 1/2 f^T P f + c^T f, s.t. h_l <= G f <= h_u."""

    P: NDArray
    c: NDArray
    G: NDArray
    h_l: NDArray
    h_u: NDArray


def cone_rows(normals: NDArray, mu: float) -> NDArray:
    """G (5n, 3n): four faces of the friction pyramid and the normal force, per foot.

    The pyramid is inscribed in the cone: each tangential component within mu/sqrt(2) of the
    normal force. Rows 5i..5i+3 must be <= 0; row 5i+4 is the normal force n_i . f_i [N].
    """
    nrm = np.atleast_2d(np.asarray(normals, dtype=float))
    nrm = nrm / np.sqrt((nrm * nrm).sum(axis=1, keepdims=True))
    n = len(nrm)
    mu_l = mu / np.sqrt(2.0)
    t1, t2 = tangent_basis(nrm)
    rows = np.stack(
        [t1 - mu_l * nrm, -t1 - mu_l * nrm, t2 - mu_l * nrm, -t2 - mu_l * nrm, nrm], axis=1
    )  # (n, 5, 3)
    G = np.zeros((n, 5, n, 3))
    G[np.arange(n), :, np.arange(n), :] = rows
    return G.reshape(5 * n, 3 * n)


def build_force_qp(
    A: NDArray,
    b: NDArray,
    normals: NDArray | None,
    mu: float,
    fz_min: NDArray,
    fz_max: NDArray,
    wrench_weight: NDArray,
    reg: float,
    G: NDArray | None = None,
) -> ForceQPProblem:
    """The QP for n stance feet.

    normals (n, 3): terrain normal at each foot; mu: friction coefficient (see cone_rows);
    fz_min, fz_max (n,) [N]: normal-force bounds; wrench_weight (6,): diagonal of S; reg: W = reg*I.
    G: precomputed cone_rows(normals, mu), to skip rebuilding them (normals is then unused).
    """
    n = A.shape[1] // 3
    if G is None:
        if normals is None:
            raise ValueError("force QP: give the foot normals or their cone rows G")
        G = cone_rows(normals, mu)
    return _assemble(A, b, G, fz_min, fz_max, np.asarray(wrench_weight, dtype=float), reg,
                     np.diag_indices(3 * n), np.full((n, 5), -np.inf), np.zeros((n, 5)))


def _assemble(A: NDArray, b: NDArray, G: NDArray, fz_min: NDArray, fz_max: NDArray, S: NDArray,
              reg: float, diag: tuple[NDArray, ...], h_l: NDArray, h_u: NDArray
              ) -> ForceQPProblem:
    """The QP of build_force_qp from the wrench matrix A, into the bound arrays h_l, h_u (n, 5)
    (their cone rows at -inf and 0; the normal-force column is written here)."""
    P = 2.0 * (A.T * S) @ A
    P[diag] += 2.0 * reg
    c = -2.0 * A.T @ (S * b)
    h_l[:, 4] = fz_min
    h_u[:, 4] = fz_max
    return ForceQPProblem(P=P, c=c, G=G, h_l=h_l.ravel(), h_u=h_u.ravel())


class ForceQPBuilder:
    """build_force_qp for a controller's ticks, without re-allocating what does not change.

    mu, wrench_weight and reg are fixed; per stance-foot count n it keeps the wrench matrix's
    constant identity blocks, the P diagonal's indices and the bound arrays (h_l's cone rows
    at -inf, h_u's at 0), and fills only what a tick changes. The assembly is build_force_qp's
    (one function, _assemble), so the problem is bitwise the same. The
    problem's h_l and h_u are this builder's arrays: valid until its next call (piqp copies
    them at setup and update).
    """

    def __init__(self, mu: float, wrench_weight: NDArray, reg: float) -> None:
        self.mu = float(mu)
        self.S = np.asarray(wrench_weight, dtype=float)
        self.reg = float(reg)
        self._per_n: dict[int, tuple[NDArray, tuple[NDArray, ...], NDArray, NDArray]] = {}

    def _arrays(self, n: int):
        arrays = self._per_n.get(n)
        if arrays is None:
            A = np.zeros((6, 3 * n))
            for i in range(n):
                A[0:3, 3 * i:3 * i + 3] = np.eye(3)
            h_l = np.full((n, 5), -np.inf)
            h_u = np.zeros((n, 5))
            arrays = self._per_n[n] = (A, np.diag_indices(3 * n), h_l, h_u)
        return arrays

    def wrench_matrix(self, feet: NDArray, com: NDArray) -> NDArray:
        """wrench_matrix(feet, com), in this builder's array for len(feet) feet (overwritten at
        its next call)."""
        A = self._arrays(len(feet))[0]
        r = feet - com  # (n, 3): the skew blocks' entries, as skew(p - com) takes them
        A[3, 1::3], A[3, 2::3] = -r[:, 2], r[:, 1]
        A[4, 0::3], A[4, 2::3] = r[:, 2], -r[:, 0]
        A[5, 0::3], A[5, 1::3] = -r[:, 1], r[:, 0]
        return A

    def build(self, feet: NDArray, com: NDArray, b: NDArray, G: NDArray, fz_min: NDArray,
              fz_max: NDArray) -> ForceQPProblem:
        """build_force_qp(wrench_matrix(feet, com), b, ..., G=G) for feet (n, 3) [m], com (3,)
        [m], b (6,), G the cone rows of the feet (cone_rows(normals, mu)), fz_min, fz_max (n,)
        [N]."""
        A = self.wrench_matrix(feet, com)
        _, diag, h_l, h_u = self._arrays(len(feet))
        return _assemble(A, b, G, fz_min, fz_max, self.S, self.reg, diag, h_l, h_u)


class QPSolveError(RuntimeError):
    """piqp did not solve the force QP; carries its status and the problem."""

    def __init__(self, status, problem: ForceQPProblem) -> None:
        super().__init__(f"force QP not solved: {status}")
        self.status = status
        self.problem = problem


class ForceQP:
    """Persistent piqp dense solvers for the force QP (one per controller: not thread-safe).

    One solver per QP size (3n variables for n stance feet), set up on its first problem and
    updated in place (``DenseSolver.update``) with every later one of that size: piqp keeps
    its workspace instead of allocating and factorising a new one per tick. Every update passes
    the whole problem (P, c, G, h_l, h_u): with ``preconditioner_reuse_on_update`` off (piqp's
    default, kept) piqp re-equilibrates the data as setup does and, as it has no warm start,
    the solution is bitwise a fresh setup's. Leaving out an unchanged G is not: piqp then
    rescales its stored, already scaled copy, and the forces differ in the last bits.
    A solver whose solve failed is dropped, so that the next problem of its size starts from a
    fresh setup as before (a precaution: in tests an updated solver after a failure solved as
    a fresh one too).
    """

    def __init__(self, max_iter: int = 100, eps: float = 1e-6) -> None:
        self.max_iter = max_iter
        self.eps = eps
        self._solvers: dict[int, piqp.DenseSolver] = {}

    def _new_solver(self) -> piqp.DenseSolver:
        solver = piqp.DenseSolver()
        solver.settings.verbose = False
        solver.settings.max_iter = self.max_iter
        solver.settings.eps_abs = self.eps
        solver.settings.eps_rel = self.eps
        return solver

    def solve(self, prob: ForceQPProblem) -> NDArray:
        """The optimal stacked forces (3n,) [N]; raises QPSolveError when piqp fails."""
        size = len(prob.c)
        P = np.asfortranarray(prob.P)
        G = np.asfortranarray(prob.G)  # no copy when the caller keeps G in Fortran order
        solver = self._solvers.get(size)
        if solver is None:
            solver = self._solvers[size] = self._new_solver()
            solver.setup(P, prob.c, None, None, G, prob.h_l, prob.h_u, None, None)
        else:
            solver.update(P=P, c=prob.c, G=G, h_l=prob.h_l, h_u=prob.h_u)
        status = solver.solve()
        if status != piqp.PIQP_SOLVED:
            del self._solvers[size]
            # a copy: a ForceQPBuilder's problem shares its bound arrays with the next one
            raise QPSolveError(status, ForceQPProblem(
                P=prob.P.copy(), c=prob.c.copy(), G=prob.G.copy(), h_l=prob.h_l.copy(),
                h_u=prob.h_u.copy()))
        return np.array(solver.result.x)
