"""The bundle honours the interior orientation's precision (issue 23): with --marks the
refined coordinates carry an extra covariance F F^T (``Observations.cov_factor``), and
the bundle's std hold its first-order part, as orient's and strip's do: checked here
against central differences of the adjustment itself (the observations moved along each
column of F and adjusted again)."""

from __future__ import annotations

import json
from dataclasses import replace

import numpy as np
import pytest
from conftest import run

from roorient.bundle import run_bundle
from roorient.bundle.block import build_block
from roorient.bundle.estimate import adjust_bundle
from roorient.bundle.simulate import simulate_block

SIG = 0.005  # mm


def _affine_factor(obs, photos, size=0.003):
    """F (2N, 6 per photo of ``photos``): an affine error of each photo's image
    coordinates (shift, scale, shear, rotation), about ``size`` mm at the format's edge."""
    cols = []
    x, y = obs.x / 115.0, obs.y / 115.0
    one = np.ones_like(x)
    for ph in photos:
        on = np.array([p == ph for p in obs.photos], float)
        for fx, fy in ((one, 0 * one), (0 * one, one), (x, 0 * x), (y, 0 * y), (0 * x, x),
                       (0 * y, y)):
            col = np.zeros((len(x), 2))
            col[:, 0], col[:, 1] = size * fx * on, size * fy * on
            cols.append(col.ravel())
    return np.column_stack(cols)


def test_the_interior_part_is_the_first_order_change_of_the_adjustment():
    """Without noise, where S = N^-1 A^T P is the adjustment's exact derivative (with
    residuals it leaves out their curvature term, as Q itself does: 4e-4 of the part in
    a noisy block)."""
    sb = simulate_block(2, 4, spacing=250.0, seed=3)
    f = _affine_factor(sb.obs, ("101", "202"))
    obs = replace(sb.obs, cov_factor=f)
    res = run_bundle(obs, sb.c, control=sb.control, sigma_image=SIG, sigma0=1.0)
    sol = res.solution
    assert sol.var_interior is not None
    plain = run_bundle(sb.obs, sb.c, control=sb.control, sigma_image=SIG, sigma0=1.0).solution
    assert plain.var_interior is None
    # the image part is the same; the std hold both parts
    np.testing.assert_allclose(sol.photo_std() ** 2,
                               plain.photo_std() ** 2 + sol.var_interior[0], rtol=1e-9)
    assert np.all(sol.photo_std() >= plain.photo_std())
    # central differences: the block adjusted again with x, y moved by +-h f_j
    b = build_block(sb.obs, sb.c, sb.control, sigma_image=SIG)
    var_c = np.zeros_like(sol.var_interior[0])
    var_p = np.zeros_like(sol.var_interior[1])
    h = 1e-3
    for j in range(f.shape[1]):
        d = f[:, j].reshape(-1, 2)
        out = []
        for sgn in (1, -1):
            moved = replace(b, xy=b.xy + sgn * h * d)
            s2 = adjust_bundle(moved, sol.angles, sol.centres, sol.xyz, sigma0=1.0)
            out.append((np.column_stack([s2.centres, s2.angles]), s2.xyz))
        var_c += ((out[0][0] - out[1][0]) / (2 * h)) ** 2
        var_p += ((out[0][1] - out[1][1]) / (2 * h)) ** 2
    np.testing.assert_allclose(sol.var_interior[0], var_c, rtol=1e-6,
                               atol=1e-8 * var_c.max())
    np.testing.assert_allclose(sol.var_interior[1], var_p, rtol=1e-6,
                               atol=1e-8 * var_p.max())
    # the photos with the affine error get the largest part, and it is not negligible
    k = [sol.block.photos.index(p) for p in ("101", "202")]
    assert np.all(sol.var_interior[0][k, :3] > 0.1 * plain.photo_std()[k, :3] ** 2)


def test_marks_give_the_bundle_record_the_interior_part(capsys):
    args = ["bundle", "samples/raw/obs.csv", "--camera", "samples/raw/camera.yaml",
            "--marks", "samples/raw/marks.csv", "--format", "json"]
    code, out, err = run(args, capsys)
    assert code == 0, err
    rec = json.loads(out)
    assert rec["precision"]["interior"] is True
    # the same observations without the factor: the image part alone is smaller
    from roorient.cli.strip_command import observations

    class S(dict):
        given = ()

    obs, focal = observations(S(camera="samples/raw/camera.yaml", file="samples/raw/obs.csv",
                                marks="samples/raw/marks.csv", transform="affine"), [])
    assert obs.cov_factor is not None
    plain = run_bundle(replace(obs, cov_factor=None), focal).solution
    rows = {p["photo"]: p for p in rec["photos"]}
    for j, ph in enumerate(plain.block.photos):
        for i, key in enumerate(("sX", "sY", "sZ")):
            if plain.photo_std()[j, i] > 1e-9:
                assert rows[ph][key] > plain.photo_std()[j, i]
    code, out, _ = run(["bundle", "samples/bundle/obs.csv", "--control",
                        "samples/bundle/control.csv", "--sigma-image", "0.005", "--format",
                        "json"], capsys)
    assert code == 0 and json.loads(out)["precision"]["interior"] is False


@pytest.mark.parametrize("robust", [None, "huber"])
def test_snooping_and_robust_keep_the_interior_part(robust):
    sb = simulate_block(2, 4, spacing=250.0, noise=SIG, seed=3)
    obs = replace(sb.obs, cov_factor=_affine_factor(sb.obs, ("103",)))
    sol = run_bundle(obs, sb.c, control=sb.control, sigma_image=SIG, sigma0=1.0,
                     snoop=robust is None, robust=robust).solution
    assert sol.var_interior is not None and sol.var_interior[0].max() > 0
