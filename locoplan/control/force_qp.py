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
    S = np.asarray(wrench_weight, dtype=float)
    P = 2.0 * (A.T * S) @ A
    P[np.diag_indices_from(P)] += 2.0 * reg
    c = -2.0 * A.T @ (S * b)
    if G is None:
        if normals is None:
            raise ValueError("force QP: give the foot normals or their cone rows G")
        G = cone_rows(normals, mu)
    h_l = np.full((n, 5), -np.inf)
    h_u = np.zeros((n, 5))
    h_l[:, 4] = fz_min
    h_u[:, 4] = fz_max
    return ForceQPProblem(P=P, c=c, G=G, h_l=h_l.ravel(), h_u=h_u.ravel())


class QPSolveError(RuntimeError):
    """piqp did not solve the force QP; carries its status and the problem."""

    def __init__(self, status, problem: ForceQPProblem) -> None:
        super().__init__(f"force QP not solved: {status}")
        self.status = status
        self.problem = problem


class ForceQP:
    """A reusable piqp dense solver for the force QP (one per controller: not thread-safe)."""

    def __init__(self, max_iter: int = 100, eps: float = 1e-6) -> None:
        self.max_iter = max_iter
        self.eps = eps

    def solve(self, prob: ForceQPProblem) -> NDArray:
        """The optimal stacked forces (3n,) [N]; raises QPSolveError when piqp fails."""
        solver = piqp.DenseSolver()
        solver.settings.verbose = False
        solver.settings.max_iter = self.max_iter
        solver.settings.eps_abs = self.eps
        solver.settings.eps_rel = self.eps
        solver.setup(
            np.asfortranarray(prob.P), prob.c, None, None,
            np.asfortranarray(prob.G), prob.h_l, prob.h_u, None, None,
        )
        status = solver.solve()
        if status != piqp.PIQP_SOLVED:
            raise QPSolveError(status, prob)
        return np.array(solver.result.x)
