"""A dense, brute-force reference of the strip's propagated covariance (tests only).

Independent of ``roorient.strip.propagate``'s recursion and its analytic derivatives:
every model's d q_k / d obs (the library's per-model Jacobians) is stacked into one
dense matrix D over all the strip's image coordinates, the whole chaining function
``outputs`` is differentiated by fourth-order central differences over every stacked
parameter, and Cov = T Sigma T^T with T = (dF/dq) D.  O(K^2) memory: small strips only.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from roorient.errors import RoorientError
from roorient.relative.iterate import orient_pair
from roorient.strip.orient import obs_index
from roorient.strip.propagate import outputs
from roorient.strip.sensitivity import model_jacobian


def chain_jacobian_dense(models, q):
    """dF/dq by the five-point stencil (steps 1e-4 bx for lengths, 1e-4 rad)."""
    steps = np.empty(len(q))
    i = 0
    for m in models:
        steps[i:i + 2] = 1e-4 * m.bx
        steps[i + 2:i + 5] = 1e-4
        steps[i + 5:i + m.size] = 1e-4 * m.bx
        i += m.size
    f0 = outputs(models, q)
    out = np.empty((len(f0), len(q)))
    for j in range(len(q)):
        def f(t, j=j):
            v = q.copy()
            v[j] += t
            return outputs(models, v)
        h = steps[j]
        out[:, j] = (-f(2 * h) + 8 * f(h) - 8 * f(-h) + f(-2 * h)) / (12 * h)
    return out


def dense_reference(obs, res, s0, extra=None, jacobians=None):
    """(Cov of ``outputs``, the observation rows in column order) of the strip ``res``;
    ``extra``: photo -> extra covariance over that photo's rows (file order, x, y);
    ``jacobians``: d q_k / d obs_k of each model (default: ``model_jacobian``)."""
    index = obs_index(obs)
    used: dict[int, int] = {}
    blocks = []
    for k, (m, g) in enumerate(zip(res.models, res.geometry)):
        cols = []
        for p in g.points:
            for ph in (g.left, g.right):
                row = index[(ph, p)]
                cols.append(used.setdefault(row, len(used)))
        i1 = [index[(g.left, p)] for p in g.points]
        i2 = [index[(g.right, p)] for p in g.points]
        o = np.column_stack([obs.x[i1], obs.y[i1], obs.x[i2], obs.y[i2]])
        if jacobians is None:
            jac = model_jacobian(o, m.focal, m.bx, m.totals, np.sqrt(1.0 / g.weights))
        else:
            jac = jacobians[k]
        blocks.append((jac, cols))
    d = np.zeros((len(res.q), 2 * len(used)))
    i = 0
    for (jac, cols), g in zip(blocks, res.geometry):
        for a, col in enumerate(cols):
            pt, side = divmod(a, 2)
            d[i:i + g.size, 2 * col] += jac[:, 4 * pt + 2 * side]
            d[i:i + g.size, 2 * col + 1] += jac[:, 4 * pt + 2 * side + 1]
        i += g.size
    rows = sorted(used, key=used.__getitem__)
    sig = np.ones(len(rows)) if obs.sigma is None else obs.sigma[rows]
    sigma_obs = np.diag(np.repeat((s0 * sig) ** 2, 2))
    if extra:
        pos = {r: 2 * j for j, r in enumerate(rows)}
        for ph, cov in extra.items():
            mine = [i for i, p in enumerate(obs.photos) if p == ph]
            for a, ra in enumerate(mine):
                for b, rb in enumerate(mine):
                    if ra in pos and rb in pos:
                        sigma_obs[pos[ra]:pos[ra] + 2, pos[rb]:pos[rb] + 2] += \
                            cov[2 * a:2 * a + 2, 2 * b:2 * b + 2]
    t = chain_jacobian_dense(res.geometry, res.q) @ d
    return t @ sigma_obs @ t.T, rows


def resolve_jacobian(solve, obs, c):
    """d q_k / d obs_k by the five-point stencil (h = 1e-4 c) of ``solve`` (obs (n, 4) ->
    q_k, the criterion re-solved from its solution): an independent reference of the
    implicit derivatives."""
    h = 1e-4 * c
    n = len(obs)
    cols = []
    for i in range(n):
        for j in range(4):
            def f(t, i=i, j=j):
                o = obs.copy()
                o[i, j] += t
                return solve(o)
            cols.append((-f(2 * h) + 8 * f(h) - 8 * f(-h) + f(-2 * h)) / (12 * h))
    return np.column_stack(cols)


def solver(pair, res, criterion):
    """q_k (totals, then X, Y, Z of each point) of ``pair`` with the coordinates obs_k."""
    def solve(obs_k):
        p = replace(pair, x1=obs_k[:, 0], y1=obs_k[:, 1], x2=obs_k[:, 2], y2=obs_k[:, 3])
        r = orient_pair(p, focal=res.focal, bx=res.bx, sigma0=1.0, std=False,
                        criterion=criterion, start=res.totals, tol=1e-13)
        if r.status != "ok":
            raise RoorientError(f"model {pair.name}: the numerical Jacobian failed: {r.error}")
        return np.concatenate([r.totals, np.column_stack([r.X, r.Y, r.Z]).ravel()])
    return solve


def pair_jacobian(solve, obs, c):
    """d q_k / d obs_k by central differences of ``solve`` (obs_k (n, 4) -> q_k, any
    criterion); shape (5 + 3n, 4n), columns point by point (x1, y1, x2, y2)."""
    h = 1e-6 * c
    n = len(obs)
    cols = []
    for i in range(n):
        for j in range(4):
            up, dn = obs.copy(), obs.copy()
            up[i, j] += h
            dn[i, j] -= h
            cols.append((solve(up) - solve(dn)) / (2 * h))
    return np.column_stack(cols).reshape(-1, 4 * n)
