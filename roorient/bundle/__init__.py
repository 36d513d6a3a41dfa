"""A strip or a block adjusted at once: the bundle (docs/bundle.md).

``run_bundle`` is the pipeline: index the block (``block``), find the approximations
(``approximations``, or an --approx table of exterior orientations), adjust
(``estimate``) and keep the result (``result``).  The normal equations are reduced to the
photos in ``normals`` and factored in their sparse structure in ``factor``; ``simulate``
makes test blocks.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from roorient.bundle.approximations import approximate, intersect_all
from roorient.bundle.block import Block, build_block
from roorient.bundle.estimate import adjust_bundle
from roorient.bundle.result import BundleResult, ChosenCovariance
from roorient.errors import InputError
from roorient.io.ground import PointTable
from roorient.io.observations import Observations
from roorient.rotation import rotation_matrix
from roorient.stats import Levels

__all__ = ["BundleResult", "run_bundle"]

#: a free network's inner constraints: the minimum trace over the points or the centres
DATUMS = ("points", "photos")


def run_bundle(obs: Observations, c: float, *, control: PointTable | None = None,
               centres: PointTable | None = None, approx: PointTable | None = None,
               sigma_image: float | None = None, sigma0: float | None = None,
               snoop: bool = False, robust: str | None = None, levels: Levels | None = None,
               angle_unit: str = "rad", datum: str = "points",
               covariance: tuple[str, ...] = (),
               warnings: list[str] | None = None) -> BundleResult:
    """Adjust the block of ``obs`` (see the module docstring).  ``approx`` is a table of
    exterior orientations (``roorient.io.exterior.read_exterior``: xyz the centres,
    sigma the angles); ``robust`` (huber, danish, igg3) replaces ``snoop`` by IRLS
    (``roorient.bundle.robust``).  ``datum`` ("points" or "photos") chooses a free
    network's inner constraints; ``covariance`` names photos and points whose full
    covariance (with the cross blocks) the result keeps (``chosen_covariance``)."""
    warn = warnings if warnings is not None else []
    if datum not in DATUMS:
        raise InputError(f"datum {datum!r}; expected one of {', '.join(DATUMS)}")
    b = replace(build_block(obs, c, control, centres, sigma_image, warn), datum=datum)
    chosen = chosen_unknowns(b, covariance)
    if approx is None:
        ap = approximate(b)
        angles, cen, xyz, tree, source = ap.angles, ap.centres, ap.xyz, ap.tree, "automatic"
    else:
        where = {p: i for i, p in enumerate(approx.points)}
        missing = [p for p in b.photos if p not in where]
        if missing:
            raise InputError(f"no exterior orientation of photo(s) {', '.join(missing[:8])}; "
                             "expected a row for every photo of the block",
                             source=approx.source)
        rows = np.array([where[p] for p in b.photos], int)
        cen = approx.xyz[rows]
        assert approx.sigma is not None
        angles = approx.sigma[rows]
        rot = np.array([rotation_matrix(*a) for a in angles])
        xyz = intersect_all(b, rot, cen, b.photo, b.point, b.xy)
        tree, source = (), approx.source
    if robust is not None:
        from roorient.bundle.robust import robust_bundle

        sol = robust_bundle(b, angles, cen, xyz, robust, sigma0=sigma0, levels=levels)
    else:
        sol = adjust_bundle(b, angles, cen, xyz, sigma0=sigma0, levels=levels, snoop=snoop)
    if sol.free and any(r == "check" for r in b.roles):
        warn.append("the check points are not compared: without control the block is a "
                    "free network, in the frame of its approximations, not of the check "
                    "points; expected control points (role control) to compare them")
    cov = None
    if chosen is not None:
        q = sol.cof.covariance(np.array(chosen[0], int), np.array(chosen[1], int))
        cov = ChosenCovariance(tuple(b.photos[j] for j in chosen[0]),
                               tuple(b.points[k] for k in chosen[1]), sol.s0 ** 2 * q)
    return BundleResult(sol, source, tuple(tree), tuple(warn), angle_unit, cov)


def chosen_unknowns(b: Block, names: tuple[str, ...]
                    ) -> tuple[list[int], list[int]] | None:
    """The photos and points named (a name that is both is both), or None for none;
    InputError for a name that is neither."""
    if not names:
        return None
    ph = {p: i for i, p in enumerate(b.photos)}
    pt = {p: i for i, p in enumerate(b.points)}
    bad = [n for n in names if n not in ph and n not in pt]
    if bad:
        raise InputError(f"--covariance: {', '.join(bad[:8])} is not a photo or a point of "
                         "the block (points seen once are left out); expected their ids")
    uniq = list(dict.fromkeys(names))
    return [ph[n] for n in uniq if n in ph], [pt[n] for n in uniq if n in pt]
