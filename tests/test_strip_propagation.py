"""The strip's propagation model by model (roorient.strip.propagate) against a dense
brute-force reference computed here (tests/_strip_reference.py: the whole chain
differentiated by fourth-order central differences, every model's Jacobian stacked into
one matrix, Cov = T Sigma T^T): the std, the blocks and the whole matrix agree to 1e-9
relative, with rejected points and with an extra covariance of the image coordinates;
the implicit derivatives of the coplanarity and collinearity criteria against re-solving."""

from __future__ import annotations

import numpy as np
import pytest
from _strip_reference import dense_reference, resolve_jacobian, solver

from roorient.io.observations import read_observations
from roorient.strip.orient import _pair_coords, obs_index, orient_strip, pair_of
from roorient.strip.sensitivity import collinearity_jacobian, coplanarity_jacobian
from roorient.strip.simulate import simulate_strip

RTOL = 1e-9


def _agree(res, ref):
    sd_ref = np.sqrt(np.clip(np.diag(ref), 0.0, None))
    live = sd_ref > 1e-12 * sd_ref.max()
    rel = np.abs(res.std - sd_ref)[live] / sd_ref[live]
    assert rel.max() <= RTOL, rel.max()
    assert np.all(res.std[~live] <= 1e-12 * sd_ref.max())


def _blocks(res, ref):
    k = len(res.models)
    cov = res.covariance
    scale = np.abs(ref).max()
    for j in range(k + 1):
        r = slice(k + 6 * j, k + 6 * j + 6)
        assert np.abs(cov.photo[j] - ref[r, r]).max() <= RTOL * scale
        if j < k:
            n = slice(k + 6 * j + 6, k + 6 * j + 12)
            assert np.abs(cov.photo_next[j] - ref[r, n]).max() <= RTOL * scale
    off = k + 6 * (k + 1)
    for i in range(len(res.chained.points)):
        r = slice(off + 3 * i, off + 3 * i + 3)
        assert np.abs(cov.point[i] - ref[r, r]).max() <= RTOL * scale


def test_simulated_strip_equals_the_dense_reference():
    obs, _ = simulate_strip(6, seed=3, noise=0.005)
    res = orient_strip(obs, bx=90.0, full_cov=True)
    ref, _ = dense_reference(obs, res, res.sigma0)
    _agree(res, ref)
    _blocks(res, ref)
    assert np.abs(res.cov - ref).max() <= RTOL * np.abs(ref).max()
    blocks_only = orient_strip(obs, bx=90.0)
    assert blocks_only.cov is None
    assert np.allclose(blocks_only.std, res.std, rtol=1e-12, atol=0)


def test_sample_with_rejected_points_equals_the_dense_reference():
    """strip6-blunder with --snoop: a point rejected in two models (a gap in the points'
    models, fewer transfer points)."""
    obs = read_observations("samples/strips/strip6-blunder.csv").observations()
    res = orient_strip(obs, bx=90.0, snoop=True, sigma0=1.0, full_cov=True)
    assert any(res.rejected)
    ref, _ = dense_reference(obs, res, 1.0)
    _agree(res, ref)
    _blocks(res, ref)


@pytest.mark.parametrize("criterion", ["coplanarity", "collinearity"])
def test_implicit_derivative_of_a_criterion_equals_re_solving(criterion):
    """d q_k / d obs from the criterion's own condition (no re-solve) against the
    five-point central differences of the criterion re-solved from its solution.  Within
    1e-8 of the largest entry: the re-solves converge to a step of 1e-13 (``solver``), and
    that bounds the reference's own accuracy at about 3e-9 (it is 2.8e-9 and 1.6e-9 with
    the three- and the five-point stencil alike)."""
    obs, _ = simulate_strip(3, seed=2, noise=0.005)
    res = orient_strip(obs, bx=90.0, sigma0=1.0, criterion=criterion, std=False)
    m, g = res.models[0], res.geometry[0]
    o = np.column_stack(_pair_coords(obs, obs_index(obs), g))
    sig = np.sqrt(1.0 / g.weights)
    if criterion == "coplanarity":
        new = coplanarity_jacobian(o, m.focal, m.bx, m.totals, sig)
    else:
        new = collinearity_jacobian(o, m.focal, m.bx, m.totals,
                                    np.column_stack([m.X, m.Y, m.Z]), sig)
    ref = resolve_jacobian(solver(pair_of(obs, g.left, g.right, m.focal), m, criterion), o,
                           m.focal)
    assert new.shape == ref.shape == (5 + 3 * len(g.points), 4 * len(g.points))
    assert np.abs(new - ref).max() <= 1e-8 * np.abs(ref).max()
    assert np.abs(ref[:5]).max() > 1e-4  # the orientation moves with the coordinates


def test_extra_image_covariance_per_photo_enters_like_the_dense_reference():
    """The hook for an interior orientation's precision: an extra (full) covariance of
    each photo's image coordinates, correlated within the photo."""
    obs, _ = simulate_strip(5, seed=4, noise=0.005)
    rng = np.random.default_rng(11)
    extra = {}
    for ph in ("2", "4"):
        n = 2 * sum(p == ph for p in obs.photos)
        a = rng.normal(0, 0.002, (n, 3))
        extra[ph] = a @ a.T + np.diag(np.full(n, 1e-6))
    res = orient_strip(obs, bx=90.0, sigma0=1.0, full_cov=True, image_cov=extra)
    plain = orient_strip(obs, bx=90.0, sigma0=1.0)
    ref, _ = dense_reference(obs, res, 1.0, extra=extra)
    _agree(res, ref)
    assert np.all(res.std >= plain.std) and res.std.sum() > 1.01 * plain.std.sum()


@pytest.mark.parametrize("snoop", [False, True])
def test_tracked_points_columns_equal_the_dense_reference(snoop):
    """``track`` (what strip --control asks for instead of the whole matrix): the
    covariance of every output with the tracked points' coordinates equals the dense
    reference's columns, in a strip long enough that the folds happen, points tracked
    from its start, middle and end (and with --snoop's rejected points, strip6-blunder)."""
    from roorient.strip.chain import point_index

    if snoop:
        obs = read_observations("samples/strips/strip6-blunder.csv").observations()
        kw = {"snoop": True, "sigma0": 1.0}
    else:
        obs, _ = simulate_strip(8, seed=5, noise=0.005)
        kw = {"sigma0": 1.0}
    first = orient_strip(obs, bx=90.0, **kw)
    pts = point_index(first.geometry)[0]
    ids = (pts[0], pts[4], pts[len(pts) // 2], pts[-1], "no such point")
    res = orient_strip(obs, bx=90.0, track=ids, **kw)
    assert res.cov is None  # no whole matrix
    ref, _ = dense_reference(obs, res, res.sigma0)
    k = len(res.models)
    want = [pts.index(p) for p in ids[:-1]]
    assert res.covariance.tracked == tuple(want)
    cols = np.concatenate([k + 6 * (k + 1) + 3 * i + np.arange(3) for i in want])
    scale = np.abs(ref).max()
    assert np.abs(res.covariance.cross - ref[:, cols]).max() <= RTOL * scale
    _agree(res, ref)


def test_control_with_tracked_points_equals_the_whole_matrix():
    """orient_absolute on the strip's blocks and tracked columns (strip --control) gives
    the object-space std of the whole matrix's, to 1e-9."""
    from roorient.absolute.result import orient_absolute
    from roorient.io.ground import PointTable
    from roorient.io.model_input import Camera, ModelInput

    obs, truth = simulate_strip(7, seed=2, noise=0.005)
    idx = [0, 3, 6, 20, 40, len(truth.points) - 1]
    rng = np.random.default_rng(3)
    ctrl = PointTable("<ctrl>", tuple(truth.points[i] for i in idx),
                      truth.xyz[idx] + rng.normal(0, 0.02, (len(idx), 3)),
                      np.full((len(idx), 3), 0.02),
                      ("control",) * 4 + ("check",) * 2, (), {"unit": "m"})
    full = orient_strip(obs, bx=90.0, sigma0=1.0, full_cov=True)
    tracked = orient_strip(obs, bx=90.0, sigma0=1.0, track=ctrl.points)
    out = []
    for res, cov in ((full, full.cov[len(full.models):, len(full.models):]),
                     (tracked, tracked.model_covariance())):
        ch = res.chained
        cams = tuple(Camera(p, ch.centres[j], ch.rotations[j])
                     for j, p in enumerate(res.photos))
        model = ModelInput("<sim>", "strip", ch.points, ch.xyz, cams)
        out.append(orient_absolute(model, ctrl, sigma0=1.0, model_cov=cov))
    a, b = out
    for x, y in ((a.precision.point_std, b.precision.point_std),
                 (a.precision.camera_std, b.precision.camera_std),
                 (a.precision.point_parts, b.precision.point_parts),
                 (a.precision.params_cov, b.precision.params_cov), (a.sim.std, b.sim.std),
                 (a.model_sd, b.model_sd)):
        assert np.allclose(x, y, rtol=1e-9, atol=0)
    assert b.precision.with_model and b.model_sd.max() > 0.02
