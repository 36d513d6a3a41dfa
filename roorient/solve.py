"""Weighted least squares for one model or a stack of models of equal N.

Given the design matrix A (M, N, 5), observations l (M, N) and weights
p (M, N), the solution minimises v^T P v with v = A x - l (eq. 4).

Method: the weighted matrix sqrt(P) A is column-scaled to unit column norms
(this removes the mixture of lengths and radians), its scaled normal matrix
is checked for rank through its eigenvalues (the condition number that the
CLI reports), and the system is then solved by QR ("qr") or by Cholesky of
the scaled normal matrix ("cholesky"); "auto", the default, takes Cholesky
where the scaled condition number is small enough for it to lose nothing
(at most 1e6: error growth below 1e-10) and QR elsewhere.  Both are stacked numpy
calls, with no Python loop over the models.  Models whose scaled condition
number exceeds ``cond_limit`` are marked singular; their numbers are NaN and
the caller turns them into a clear error (see ``roorient.adjustment.explain``).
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


def _qr_solve(bs: np.ndarray, lw: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Scaled solution and scaled cofactor matrix by QR of sqrt(P) A S^-1."""
    q, r = np.linalg.qr(bs)
    rhs = np.einsum("mnk,mn->mk", q, lw)
    xs = np.linalg.solve(r, rhs[..., None])[..., 0]
    r_inv = np.linalg.inv(r)
    return xs, r_inv @ np.swapaxes(r_inv, -1, -2)


def _cholesky_solve(ns: np.ndarray, bs: np.ndarray, lw: np.ndarray
                    ) -> tuple[np.ndarray, np.ndarray]:
    """Scaled solution and cofactor matrix by Cholesky of the scaled normal matrix."""
    c_inv = np.linalg.inv(np.linalg.cholesky(ns))
    qs = np.swapaxes(c_inv, -1, -2) @ c_inv
    rhs = np.einsum("mnk,mn->mk", bs, lw)
    return np.einsum("mij,mj->mi", qs, rhs), qs


#: a column smaller than this fraction of its reference size counts as zero
NEGLIGIBLE = 1e-6

#: with method "auto", systems whose scaled condition number is at most this are
#: solved by Cholesky (error growth cond * eps <= 1e-10 relative), the rest by QR
AUTO_CHOLESKY_COND = 1e6


def solve_stack(
    a: np.ndarray,
    l: np.ndarray,
    p: np.ndarray,
    *,
    method: str = "auto",
    cond_limit: float = COND_LIMIT,
    reference: np.ndarray | None = None,
    negligible: float = NEGLIGIBLE,
) -> StackSolution:
    """Solve M weighted least-squares problems at once.  See the module docstring.

    ``method``: "qr" (every system by QR), "cholesky" (every system by Cholesky
    of the column-scaled normal matrix), or "auto" (the default: Cholesky where
    the scaled condition number is at most ``AUTO_CHOLESKY_COND``, which covers
    every sensible relative-orientation layout about the diagonalising centre,
    and QR for the others).

    ``reference`` (M, 5), when given, is the size each column of sqrt(P) A should
    have (``roorient.model.reference_scale``); a column below ``negligible``
    times it counts as zero, so the model is singular even though column
    scaling would make it look well conditioned.
    """
    if method not in ("auto", "qr", "cholesky"):
        raise ValueError(f"unknown method {method!r}; expected 'auto', 'qr' or 'cholesky'")
    a = np.asarray(a, dtype=float)
    l = np.asarray(l, dtype=float)
    p = np.asarray(p, dtype=float)
    if a.ndim == 2:
        a, l, p = a[None], l[None], p[None]
    m, n, k = a.shape
    sw = np.sqrt(p)
    b = a * sw[..., None]
    lw = l * sw
    scale = np.sqrt((b * b).sum(axis=1))
    zero_col = ~(scale > 0) | ~np.isfinite(scale)
    if reference is not None:
        zero_col |= scale < negligible * np.asarray(reference, dtype=float)
    safe_scale = np.where(zero_col, 1.0, scale)
    bs = b / safe_scale[:, None, :]
    ns = np.swapaxes(bs, -1, -2) @ bs
    ns = np.where(np.isfinite(ns), ns, 0.0)
    evals = np.linalg.eigvalsh(ns)
    lam_min = evals[:, 0]
    lam_max = evals[:, -1]
    with np.errstate(divide="ignore", invalid="ignore"):
        cond = np.where(lam_min > 0, lam_max / lam_min, np.inf)
    singular = zero_col.any(axis=1) | ~(cond <= cond_limit) | (n < k)
    null_vector = np.full((m, k), np.nan)
    if singular.any():
        null_vector[singular] = np.linalg.eigh(ns[singular])[1][:, :, 0]
        # replace singular systems by a harmless identity so the stack can be solved
        eye = np.eye(k)
        bs = bs.copy()
        bs[singular] = 0.0
        if n >= k:
            bs[singular, :k, :] = eye
        ns = ns.copy()
        ns[singular] = eye
    if method == "qr" and n >= k:
        use_qr = np.ones(m, dtype=bool)
    elif method == "auto" and n >= k:
        use_qr = ~(cond <= AUTO_CHOLESKY_COND) & ~singular
    else:
        use_qr = np.zeros(m, dtype=bool)
    xs = np.empty((m, k))
    qs = np.empty((m, k, k))
    if use_qr.all():
        xs, qs = _qr_solve(bs, lw)
    elif not use_qr.any():
        xs, qs = _cholesky_solve(ns, bs, lw)
    else:
        xs[use_qr], qs[use_qr] = _qr_solve(bs[use_qr], lw[use_qr])
        ch = ~use_qr
        xs[ch], qs[ch] = _cholesky_solve(ns[ch], bs[ch], lw[ch])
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
