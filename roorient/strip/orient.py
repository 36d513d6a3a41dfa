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

The raw chain (``roorient.interior.raw.refined_observations``) gives, besides the
observations, the factor F of the interior orientation's part of their covariance (F Fᵀ,
a block of columns per photo).  It enters as an extra input covariance: with D the
stacked d q / d obs, the chained outputs get (dF/dq) (D F) (D F)ᵀ (dF/dq)ᵀ on top of the
image part, and the models' own std sqrt(diag(D_k Sigma D_kᵀ + (D_k F)(D_k F)ᵀ)).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, replace
from typing import Any

import numpy as np

from roorient.errors import InputError, RoorientError
from roorient.io.images import ImagePair
from roorient.io.observations import Observations
from roorient.relative.iterate import orient_pair
from roorient.relative.result import OrientResult
from roorient.strip.chain import Chained, ModelGeometry, chain, point_index, transfer_points
from roorient.strip.propagate import ModelSensitivity, StripCovariance, image_roots, propagate
from roorient.strip.sensitivity import (
    collinearity_jacobian,
    coplanarity_jacobian,
    model_jacobian,
)


@dataclass(frozen=True)
class StripResult:
    photos: tuple[str, ...]  # the photos of the chained part
    models: tuple[OrientResult, ...]
    geometry: tuple[ModelGeometry, ...]
    q: np.ndarray  # stacked parameters
    chained: Chained | None
    covariance: StripCovariance | None  # of propagate.outputs, in blocks (or full)
    sigma0: float | None
    sigma0_source: str
    model_std: tuple[np.ndarray, ...]  # std of each model's by, bz, omega, phi, kappa
    stopped: str | None  # why the strip stopped early (None: every model joined)
    requested: tuple[str, ...]  # every photo asked for
    unit: str
    criterion: str = "parallax"
    rejected: tuple[tuple[dict[str, Any], ...], ...] = ()  # per model: snooped/rejected points
    #: the interior orientation's part of ``covariance`` (None: no interior orientation)
    cov_interior: StripCovariance | None = None
    model_std_interior: tuple[np.ndarray, ...] = ()  # its part of model_std

    @property
    def status(self) -> str:
        return "ok" if self.stopped is None else "partial"

    @property
    def std(self) -> np.ndarray | None:
        """The std of every output of ``propagate.outputs`` (None: no propagation)."""
        return None if self.covariance is None else self.covariance.std()

    def model_covariance(self) -> Any:
        """The covariance of the chained strip as ``roorient.absolute`` reads it (a
        ``ModelCovariance``: cameras, then points, the scales left out), with the points
        of ``orient_strip(track=...)``; None without a propagation or tracked points."""
        from roorient.absolute.model_cov import ModelCovariance

        cov = self.covariance
        if cov is None or cov.cross is None:
            return None
        return ModelCovariance(cov.photo, cov.point, cov.tracked, cov.cross[len(self.models):])

    @property
    def cov(self) -> np.ndarray | None:
        """The whole covariance matrix of the outputs, when it was asked for
        (``orient_strip(..., full_cov=True)``)."""
        return None if self.covariance is None else self.covariance.full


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
                 snoop: bool = False, robust: str | None = None, full_cov: bool = False,
                 image_cov: Mapping[str, np.ndarray] | None = None,
                 interior: np.ndarray | None = None,
                 sigma_image: float | None = None,
                 track: tuple[str, ...] = ()) -> StripResult:
    """Orient every consecutive pair (``orient_pair`` with ``criterion``, ``snoop``,
    ``robust``), join the models and propagate their covariance.  ``interior`` (2 N, m):
    the factor of the interior orientation's part of the covariance of the observations
    (rows x, y of every observation row; ``refined_observations``), or None.

    A point that a pair's snooping / robust estimation rejects is left out of that model:
    it carries no scale (it is no transfer point of that model) and does not enter the
    strip's coordinates of the point; the record names it under the model.

    ``full_cov``: keep the whole covariance matrix (``StripResult.cov``; memory grows with
    the square of the strip), not only its blocks.  ``image_cov``: an extra covariance of
    each photo's image coordinates (photo -> (2m, 2m) over its m observation rows in the
    order of the file, x and y of each row in turn, in the image unit squared), added to
    sigma0^2 diag(sigma_i^2): e.g. the propagated precision of its interior orientation.
    ``sigma_image``: the std of every image coordinate (``roorient.relative.weighting``);
    sigma0 then defaults to 1.  ``track``: point ids (a ground control's; ids not in the
    strip are passed over) whose covariance with every output is kept, in linear time
    (``StripCovariance.cross``: what ``strip --control`` needs, without ``full_cov``)."""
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
    cov: StripCovariance | None = None
    model_std: tuple[np.ndarray, ...] = ()
    part: tuple[StripCovariance | None, tuple[np.ndarray, ...]] = (None, ())
    if std and s0 is not None:
        cov, model_std, part = strip_covariance(obs, models, gt, q, s0, criterion, pairs,
                                                full=full_cov, image_cov=image_cov,
                                                interior=interior, track=track)
    return StripResult(tuple(order[:len(models) + 1]), tuple(models), gt, q, ch, cov, s0,
                       source, model_std, stopped, tuple(order), unit, criterion,
                       tuple(m.rejected for m in models), part[0], part[1])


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
                     criterion: str = "parallax", pairs: list[ImagePair] | None = None,
                     full: bool = False, image_cov: Mapping[str, np.ndarray] | None = None,
                     interior: np.ndarray | None = None, track: tuple[str, ...] = ()
                     ) -> tuple[StripCovariance, tuple[np.ndarray, ...],
                                tuple[StripCovariance | None, tuple[np.ndarray, ...]]]:
    """Every model's d q_k / d obs, and the propagation along the strip (``propagate``):
    (the covariance, the models' std, (the interior part of the covariance, of the
    models' std)).

    ``interior`` (2 N, m): the factor F of the interior orientation's covariance of the
    observations (rows x, y of every observation row; ``refined_observations``).  Each
    photo's block F_j F_jᵀ enters as an extra covariance of its image coordinates (the
    photos' transforms are independent, so F has no cross terms between photos), beside
    ``image_cov``.  Its part of every variance is the difference between the propagation
    with it and without it (the sources are independent, so the variances add).

    d q_k / d obs: the implicit derivative of each criterion's solution
    (``roorient.strip.sensitivity``: ``model_jacobian`` for the parallax criterion,
    ``coplanarity_jacobian``, ``collinearity_jacobian``).  The sources of photo j are the
    x, y of its observation rows that a model uses, in the order the models first use
    them.  ``track``: point ids whose covariance with every output is kept
    (``propagate``'s ``track``)."""
    index = obs_index(obs)
    at = {p: i for i, p in enumerate(point_index(geoms)[0])}
    tracked = tuple(at[p] for p in dict.fromkeys(track) if p in at)
    photos = [geoms[0].left] + [g.right for g in geoms]
    local: list[dict[int, int]] = [{} for _ in photos]  # obs row -> place in photo j
    sens = []
    for k, (m, g) in enumerate(zip(models, geoms)):
        places = []
        for j, ph in ((k, g.left), (k + 1, g.right)):
            rows = [index[(ph, p)] for p in g.points]
            where = [local[j].setdefault(r, len(local[j])) for r in rows]
            places.append((2 * np.array(where, int)[:, None] + np.arange(2)).ravel())
        obs_k = np.column_stack(_pair_coords(obs, index, g))
        sig = np.sqrt(1.0 / g.weights)  # the pair's sigmas (the criteria's own weights)
        if criterion == "coplanarity":
            jac = coplanarity_jacobian(obs_k, m.focal, m.bx, m.totals, sig)
        elif criterion == "collinearity":
            jac = collinearity_jacobian(obs_k, m.focal, m.bx, m.totals,
                                        np.column_stack([m.X, m.Y, m.Z]), sig)
        else:
            jac = model_jacobian(obs_k, m.focal, m.bx, m.totals, sig)
        sens.append(ModelSensitivity(jac, places[0], places[1]))
    sigma = {}
    for j, rows_j in enumerate(local):
        order = sorted(rows_j, key=rows_j.__getitem__)
        sig = np.ones(len(order)) if obs.sigma is None else obs.sigma[order]
        sigma[j] = np.repeat(s0 * sig, 2)
    extra: dict[int, np.ndarray] = {}
    if image_cov:
        extra = {j: _extra_block(obs, photos[j], local[j], image_cov[photos[j]])
                 for j in range(len(photos)) if photos[j] in image_cov}
    if interior is None:
        cov = propagate(geoms, q, tuple(sens), image_roots(sigma, extra or None, len(photos)),
                        full, tracked)
        return cov, _theta_std(cov), (None, ())
    without = propagate(geoms, q, tuple(sens),
                        image_roots(sigma, extra or None, len(photos)), full, tracked)
    for j, ph in enumerate(photos):
        rows = [i for i, p in enumerate(obs.photos) if p == ph]
        f_j = interior[(2 * np.array(rows, int)[:, None] + np.arange(2)).ravel()]
        block = _extra_block(obs, ph, local[j], f_j @ f_j.T)
        extra[j] = extra[j] + block if j in extra else block
    cov = propagate(geoms, q, tuple(sens), image_roots(sigma, extra, len(photos)), full,
                    tracked)
    part = StripCovariance(
        cov.scale_var - without.scale_var, cov.photo - without.photo,
        cov.photo_next - without.photo_next, cov.point - without.point,
        cov.theta - without.theta,
        None if cov.full is None or without.full is None else cov.full - without.full,
        tracked, None if cov.cross is None or without.cross is None
        else cov.cross - without.cross)
    return cov, _theta_std(cov), (part, _theta_std(part))


def _theta_std(cov: StripCovariance) -> tuple[np.ndarray, ...]:
    """Each model's std of by, bz, omega, phi, kappa."""
    return tuple(np.sqrt(np.clip(np.diag(t), 0.0, None)) for t in cov.theta)


def _extra_block(obs: Observations, photo: str, local: dict[int, int], cov: np.ndarray
                 ) -> np.ndarray:
    """The rows and columns of a photo's extra covariance (over all its observation rows,
    file order, x and y of each) that belong to its sources, in their order."""
    rows = [i for i, ph in enumerate(obs.photos) if ph == photo]
    cov = np.asarray(cov, float)
    if cov.shape != (2 * len(rows), 2 * len(rows)):
        raise InputError(f"the extra covariance of photo '{photo}' is {cov.shape}; expected "
                         f"({2 * len(rows)}, {2 * len(rows)}) for its {len(rows)} rows",
                         source=obs.source)
    pos = {r: i for i, r in enumerate(rows)}
    order = sorted(local, key=local.__getitem__)
    idx = (2 * np.array([pos[r] for r in order], int)[:, None] + np.arange(2)).ravel()
    out: np.ndarray = cov[np.ix_(idx, idx)]
    return out


def _pair_coords(obs: Observations, index: dict[tuple[str, str], int], g: ModelGeometry
                 ) -> tuple[np.ndarray, ...]:
    i1 = np.array([index[(g.left, p)] for p in g.points], int)
    i2 = np.array([index[(g.right, p)] for p in g.points], int)
    return obs.x[i1], obs.y[i1], obs.x[i2], obs.y[i2]
