"""A strip or a block adjusted at once: the bundle (docs/bundle.md).

``run_bundle`` is the pipeline: index the block (``block``), find the approximations
(``approximations``, or an --approx table of exterior orientations), adjust
(``estimate``) and keep the result (``result``).  The normal equations are reduced to the
photos in ``normals``; ``simulate`` makes test blocks.
"""

from __future__ import annotations

import numpy as np

from roorient.bundle.approximations import approximate, intersect_all
from roorient.bundle.block import build_block
from roorient.bundle.estimate import adjust_bundle
from roorient.bundle.result import BundleResult
from roorient.errors import InputError
from roorient.io.ground import PointTable
from roorient.io.observations import Observations
from roorient.rotation import rotation_matrix
from roorient.stats import Levels

__all__ = ["BundleResult", "run_bundle"]


def run_bundle(obs: Observations, c: float, *, control: PointTable | None = None,
               centres: PointTable | None = None, approx: PointTable | None = None,
               sigma_image: float | None = None, sigma0: float | None = None,
               snoop: bool = False, robust: str | None = None, levels: Levels | None = None,
               angle_unit: str = "rad",
               warnings: list[str] | None = None) -> BundleResult:
    """Adjust the block of ``obs`` (see the module docstring).  ``approx`` is a table of
    exterior orientations (``roorient.io.exterior.read_exterior``: xyz the centres,
    sigma the angles); ``robust`` (huber, danish, igg3) replaces ``snoop`` by IRLS
    (``roorient.bundle.robust``)."""
    warn = warnings if warnings is not None else []
    b = build_block(obs, c, control, centres, sigma_image, warn)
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
    return BundleResult(sol, source, tuple(tree), tuple(warn), angle_unit)
