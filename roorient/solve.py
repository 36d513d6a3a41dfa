"""Weighted least squares for one model or a stack of models of equal N.

Given the design matrix A (M, N, 5), observations l (M, N) and weights
p (M, N), the solution minimises v^T P v with v = A x - l (eq. 4).

Method: the weighted matrix sqrt(P) A is column-scaled to unit column norms
(this removes the mixture of lengths and radians), its scaled normal matrix
is checked for rank through its eigenvalues (the condition number that the
CLI reports), and the system is then solved by QR ("qr", the default) or by
Cholesky of the scaled normal matrix ("cholesky").  Both are stacked numpy
calls, with no Python loop over the models.  Models whose scaled condition
number exceeds ``cond_limit`` are marked singular; their numbers are NaN and
the caller turns them into a clear error (see ``roorient.geometry``).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

#: scaled normal matrices above this condition number are treated as singular
COND_LIMIT = 1e10


@dataclass(frozen=True)
class StackSolution:
    """Arrays of a stacked adjustment; axis 0 is the model."""

    x: np.ndarray  # (M, 5) solved elements
    Q: np.ndarray  # (M, 5, 5) cofactor matrix (A^T P A)^-1
    v: np.ndarray  # (M, N) residuals v = A x - l
    vtpv: np.ndarray  # (M,) v^T P v
    cond: np.ndarray  # (M,) condition number of the column-scaled normal matrix
    singular: np.ndarray  # (M,) bool: undetermined geometry
    scale: np.ndarray  # (M, 5) column norms of sqrt(P) A
    null_vector: np.ndarray  # (M, 5) eigenvector of the smallest eigenvalue (scaled)


def solve_stack(
    a: np.ndarray,
    l: np.ndarray,
    p: np.ndarray,
    *,
    method: str = "qr",
    cond_limit: float = COND_LIMIT,
) -> StackSolution:
    """Solve M weighted least-squares problems at once.  See the module docstring."""
    a = np.asarray(a, dtype=float)
    l = np.asarray(l, dtype=float)
    p = np.asarray(p, dtype=float)
    if a.ndim == 2:
        a, l, p = a[None], l[None], p[None]
    m, n, k = a.shape
    sw = np.sqrt(p)
    b = a * sw[..., None]
    lw = l * sw
    scale = np.sqrt(np.einsum("mnk,mnk->mk", b, b))
    zero_col = ~(scale > 0) | ~np.isfinite(scale)
    safe_scale = np.where(zero_col, 1.0, scale)
    bs = b / safe_scale[:, None, :]
    ns = np.einsum("mni,mnj->mij", bs, bs)
    ns = np.where(np.isfinite(ns), ns, 0.0)
    evals, evecs = np.linalg.eigh(ns)
    lam_min = evals[:, 0]
    lam_max = evals[:, -1]
    with np.errstate(divide="ignore", invalid="ignore"):
        cond = np.where(lam_min > 0, lam_max / lam_min, np.inf)
    singular = zero_col.any(axis=1) | ~(cond <= cond_limit) | (n < k)
    null_vector = evecs[:, :, 0]

    # replace singular systems by a harmless identity so the stack can be solved
    eye = np.eye(k)
    if singular.any():
        bs = bs.copy()
        bs[singular] = 0.0
        bs[singular, :k, :] = eye if n >= k else 0.0
        ns = ns.copy()
        ns[singular] = eye
    if method == "qr" and n >= k:
        q, r = np.linalg.qr(bs)
        rhs = np.einsum("mnk,mn->mk", q, lw)
        xs = np.linalg.solve(r, rhs[..., None])[..., 0]
        r_inv = np.linalg.inv(r)
        qs = r_inv @ np.swapaxes(r_inv, -1, -2)
    elif method == "cholesky" or n < k:
        c = np.linalg.cholesky(ns)
        rhs = np.einsum("mnk,mn->mk", bs, lw)
        c_inv = np.linalg.inv(c)
        qs = np.swapaxes(c_inv, -1, -2) @ c_inv
        xs = np.einsum("mij,mj->mi", qs, rhs)
    else:
        raise ValueError(f"unknown method {method!r}; expected 'qr' or 'cholesky'")
    x = xs / safe_scale
    qmat = qs / (safe_scale[:, :, None] * safe_scale[:, None, :])
    v = np.einsum("mnk,mk->mn", a, x) - l
    vtpv = np.einsum("mn,mn,mn->m", p, v, v)
    if singular.any():
        x[singular] = np.nan
        qmat[singular] = np.nan
        v[singular] = np.nan
        vtpv[singular] = np.nan
    return StackSolution(
        x=x,
        Q=qmat,
        v=v,
        vtpv=vtpv,
        cond=cond,
        singular=singular,
        scale=scale,
        null_vector=null_vector,
    )
