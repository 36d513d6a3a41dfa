"""A strip of photos: every consecutive pair oriented by ``orient_pair``, the models joined
by successive model connection (``roorient.strip.chain``), and the precision
propagated along the strip with every model's full covariance
(``roorient.strip.propagate``).

Weights: the image coordinates' std are the observations' ``sigma`` column, else 1 (equal
weights; ``m0`` is then the image-coordinate std in the image unit).  sigma0 is the a
priori one (``--sigma0``) when given, else the pooled m0 of the models,
sqrt(sum f_k m0_k^2 / sum f_k).

A model that fails (too few points, no convergence, rays that do not meet) or a transfer
with fewer than 2 common points stops the strip at that model: the result holds the
models before it and ``stopped`` says why.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, replace
from typing import Any

import numpy as np

from roorient.errors import InputError, RoorientError
from roorient.io.images import ImagePair
from roorient.io.observations import Observations
from roorient.relative.iterate import orient_pair
from roorient.relative.result import OrientResult
from roorient.strip.chain import Chained, ModelGeometry, chain, transfer_points
from roorient.strip.propagate import model_jacobian, pair_jacobian, propagate


@dataclass(frozen=True)
class StripResult:
    photos: tuple[str, ...]  # the photos of the chained part
    models: tuple[OrientResult, ...]
    geometry: tuple[ModelGeometry, ...]
    q: np.ndarray  # stacked parameters
    chained: Chained | None
    cov: np.ndarray | None  # covariance of strip_cov.outputs
    sigma0: float | None
    sigma0_source: str
    model_std: tuple[np.ndarray, ...]  # std of each model's by, bz, omega, phi, kappa
    stopped: str | None  # why the strip stopped early (None: every model joined)
    requested: tuple[str, ...]  # every photo asked for
    unit: str
    criterion: str = "parallax"
    rejected: tuple[tuple[dict[str, Any], ...], ...] = ()  # per model: snooped/rejected points

    @property
    def status(self) -> str:
        return "ok" if self.stopped is None else "partial"


def pair_of(obs: Observations, left: str, right: str, focal: float | None) -> ImagePair:
    """The points seen on both photos, in the order of the left photo's rows
    (``Observations.pair``); without a sigma column every coordinate gets 1."""
    pair = obs.pair(left, right, focal=focal)
    return pair if pair.sigma is not None else replace(pair, sigma=np.ones(pair.n))


def obs_index(obs: Observations) -> dict[tuple[str, str], int]:
    return {(ph, pt): i for i, (ph, pt) in enumerate(zip(obs.photos, obs.points))}


def orient_strip(obs: Observations, photos: tuple[str, ...] | None = None, *,
                 focal: float | None = None, bx: float | None = None,
                 sigma0: float | None = None, std: bool = True, criterion: str = "parallax",
                 snoop: bool = False, robust: str | None = None,
                 sigma_image: float | None = None) -> StripResult:
    """Orient every consecutive pair (``orient_pair`` with ``criterion``, ``snoop``,
    ``robust``), join the models and propagate their covariance.

    A point that a pair's snooping / robust estimation rejects is left out of that model:
    it carries no scale (it is no transfer point of that model) and does not enter the
    strip's coordinates of the point; the record names it under the model.

    ``sigma_image``: the std of every image coordinate (``roorient.relative.weighting``);
    sigma0 then defaults to 1."""
    from roorient.relative.weighting import sigma0_for, with_sigma_image

    obs = with_sigma_image(obs, sigma_image)
    sigma0 = sigma0_for(sigma0, sigma_image)
    order = photos if photos is not None else obs.photo_order()
    known = set(obs.photos)
    for p in order:
        if p not in known:
            raise InputError(f"photo '{p}' has no observation; expected one of "
                             f"{', '.join(obs.photo_order())}", source=obs.source)
    if len(order) < 2:
        raise InputError(f"the strip has {len(order)} photo; expected at least 2",
                         source=obs.source)
    if focal is None:
        focal = obs.focal  # '# focal:' (checked by the reader, roorient.io.observations)
    if bx is None:
        bx = obs.bx
    models: list[OrientResult] = []
    geoms: list[ModelGeometry] = []
    pairs: list[ImagePair] = []
    stopped = None
    for k in range(len(order) - 1):
        left, right = order[k], order[k + 1]
        pair = pair_of(obs, left, right, focal)
        try:
            res = orient_pair(pair, focal=focal, bx=bx if k == 0 else None, sigma0=sigma0,
                              std=False, criterion=criterion, snoop=snoop, robust=robust)
        except RoorientError as exc:
            stopped = f"model {left}-{right} failed: {exc.message}"
            break
        if res.status != "ok":
            stopped = f"model {left}-{right} failed: {res.error}"
            break
        res, used = accepted_part(res, pair)
        w = 1.0 / np.asarray(used.sigma, float) ** 2
        g = ModelGeometry(left, right, res.bx, res.points, w)
        if geoms:
            tp = transfer_points(geoms[-1], g)
            if len(tp) < 2:
                stopped = (f"model {left}-{right}: the transfer from model "
                           f"{geoms[-1].left}-{geoms[-1].right} has {len(tp)} common "
                           "point(s); expected at least 2 points seen on photos "
                           f"{geoms[-1].left}, {left} and {right}")
                break
        models.append(res)
        geoms.append(g)
        pairs.append(used)
    unit = obs.unit
    if not models:
        return StripResult(tuple(order[:1]), (), (), np.zeros(0), None, None, None, "none",
                           (), stopped, tuple(order), unit, criterion)
    gt = tuple(geoms)
    q = np.concatenate([np.concatenate([m.totals, np.column_stack([m.X, m.Y, m.Z]).ravel()])
                        for m in models])
    ch = chain(gt, q)
    f = sum(m.n - 5 for m in models)
    pooled = (float(np.sqrt(sum((m.n - 5) * (m.m0 or 0.0) ** 2 for m in models) / f))
              if f > 0 else None)
    s0, source = (sigma0, "a priori") if sigma0 is not None else (pooled, "pooled m0")
    cov: np.ndarray | None = None
    model_std: tuple[np.ndarray, ...] = ()
    if std and s0 is not None:
        cov, model_std = strip_covariance(obs, models, gt, q, s0, criterion, pairs)
    return StripResult(tuple(order[:len(models) + 1]), tuple(models), gt, q, ch, cov, s0,
                       source, model_std, stopped, tuple(order), unit, criterion,
                       tuple(m.rejected for m in models))


def accepted_part(res: OrientResult, pair: ImagePair) -> tuple[OrientResult, ImagePair]:
    """The result and the pair restricted to the points the final solution used (all of
    them without --snoop / --robust); ``res.rejected`` keeps the names of the others."""
    if res.accepted is None or bool(np.all(res.accepted)):
        return res, pair
    a = np.asarray(res.accepted, bool)
    idx = np.flatnonzero(a)
    used = replace(pair, points=tuple(pair.points[i] for i in idx),
                   x1=pair.x1[idx], y1=pair.y1[idx], x2=pair.x2[idx], y2=pair.y2[idx],
                   sigma=None if pair.sigma is None else pair.sigma[idx],
                   lines=tuple(pair.lines[i] for i in idx) if pair.lines else ())
    kept = replace(res, points=used.points, X=res.X[idx], Y=res.Y[idx], Z=res.Z[idx],
                   lines=tuple(res.lines[i] for i in idx) if res.lines else (),
                   py=res.py[idx], accepted=None,
                   point_std=None if res.point_std is None else res.point_std[idx])
    return kept, used


def strip_covariance(obs: Observations, models: list[OrientResult],
                     geoms: tuple[ModelGeometry, ...], q: np.ndarray, s0: float,
                     criterion: str = "parallax", pairs: list[ImagePair] | None = None
                     ) -> tuple[np.ndarray, tuple[np.ndarray, ...]]:
    """Stack every model's d q_k / d obs over the strip's observations and propagate.

    d q_k / d obs: for the parallax criterion ``model_jacobian`` (the implicit derivative
    of the y-parallax least squares); for coplanarity and collinearity central
    differences of ``orient_pair`` itself on the model's used points, every run started
    from the solution (``pair_jacobian``)."""
    index = obs_index(obs)
    used: dict[int, int] = {}  # observation row -> column block (x, y at 2j, 2j + 1)
    blocks: list[tuple[np.ndarray, list[int]]] = []
    for m, g in zip(models, geoms):
        cols = []
        for p in g.points:
            for ph in (g.left, g.right):
                row = index[(ph, p)]
                if row not in used:
                    used[row] = len(used)
                cols.append(used[row])
        obs_k = np.column_stack([m_x for m_x in _pair_coords(obs, index, g)])
        sig = np.sqrt(1.0 / g.weights)
        if criterion == "parallax" or pairs is None:
            jac = model_jacobian(obs_k, m.focal, m.bx, m.totals, sig)
        else:
            jac = pair_jacobian(_solver(pairs[len(blocks)], m, criterion), obs_k, m.focal)
        blocks.append((jac, cols))
    n_obs = 2 * len(used)
    d = np.zeros((len(q), n_obs))
    i = 0
    for (jac, cols), g in zip(blocks, geoms):
        for a, col in enumerate(cols):  # point a // 2, photo a % 2 (left, right)
            pt, side = divmod(a, 2)
            d[i:i + g.size, 2 * col] += jac[:, 4 * pt + 2 * side]
            d[i:i + g.size, 2 * col + 1] += jac[:, 4 * pt + 2 * side + 1]
        i += g.size
    sig_rows = np.ones(n_obs)
    if obs.sigma is not None:
        for row, j in used.items():
            sig_rows[2 * j] = sig_rows[2 * j + 1] = obs.sigma[row]
    ds = d * (s0 * sig_rows)[None, :]
    model_std = []
    i = 0
    for g in geoms:
        blk = ds[i:i + 5]
        model_std.append(np.sqrt(np.diag(blk @ blk.T)))
        i += g.size
    return propagate(geoms, q, d, s0 * sig_rows), tuple(model_std)


def _solver(pair: ImagePair, res: OrientResult, criterion: str
            ) -> Callable[[np.ndarray], np.ndarray]:
    """q_k (totals, then X, Y, Z of each point) of ``pair`` with the coordinates obs_k."""
    def solve(obs_k: np.ndarray) -> np.ndarray:
        p = replace(pair, x1=obs_k[:, 0], y1=obs_k[:, 1], x2=obs_k[:, 2], y2=obs_k[:, 3])
        r = orient_pair(p, focal=res.focal, bx=res.bx, sigma0=1.0, std=False,
                        criterion=criterion, start=res.totals, tol=1e-13)
        if r.status != "ok":
            raise RoorientError(f"model {pair.name}: the numerical Jacobian failed: {r.error}")
        return np.concatenate([r.totals, np.column_stack([r.X, r.Y, r.Z]).ravel()])
    return solve


def _pair_coords(obs: Observations, index: dict[tuple[str, str], int], g: ModelGeometry
                 ) -> tuple[np.ndarray, ...]:
    i1 = np.array([index[(g.left, p)] for p in g.points], int)
    i2 = np.array([index[(g.right, p)] for p in g.points], int)
    return obs.x[i1], obs.y[i1], obs.x[i2], obs.y[i2]
