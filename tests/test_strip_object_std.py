"""The object-space std of a strip oriented to ground control: the strip's propagated
covariance carried through the similarity, plus the control fit's own
(roorient.absolute.precision), against a seeded Monte Carlo with known truth."""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from roorient.absolute.result import orient_absolute
from roorient.io.ground import PointTable
from roorient.io.model_input import Camera, ModelInput
from roorient.strip.orient import orient_strip
from roorient.strip.simulate import simulate_strip

BX = 92.0
NOISE = 0.005  # mm, image
CTRL = 0.02  # m, control


def _absolute(res, control, with_cov=True, cov=None):
    ch = res.chained
    cams = tuple(Camera(p, ch.centres[j], ch.rotations[j]) for j, p in enumerate(res.photos))
    model = ModelInput("<sim>", "strip", ch.points, ch.xyz, cams)
    k = len(res.models)
    if cov is None and with_cov:
        cov = res.cov[k:, k:]
    return orient_absolute(model, control, sigma0=1.0, model_cov=cov)


def _control(truth, rng=None):
    """Full control at the nadir points of photos 1 and 2 (the start of the strip)."""
    idx = list(range(6))
    xyz = truth.xyz[idx].copy()
    if rng is not None:
        xyz = xyz + rng.normal(0, CTRL, xyz.shape)
    return PointTable("<ctrl>", tuple(truth.points[i] for i in idx), xyz,
                      np.full((len(idx), 3), CTRL), ("control",) * len(idx), (),
                      {"unit": "m"})


def test_weights_hold_the_model_precision_and_control_can_be_realistic():
    """With the strip's covariance, the control's 0.02 m and the model points' own
    precision at object scale weight the fit: m0 is then near 1 with sigma0 = 1 (the
    global test passes), where the control's sigmas alone make it fail."""
    obs, truth = simulate_strip(5, seed=1, noise=NOISE)
    res = orient_strip(obs, focal=152.0, bx=BX, sigma0=1.0, full_cov=True)
    ctrl = _control(truth, np.random.default_rng(5))
    a = _absolute(res, ctrl)
    assert a.model_sd is not None and a.model_sd.max() > 5 * CTRL
    assert a.sim.global_test is not None and a.sim.global_test.passed
    b = _absolute(res, ctrl, with_cov=False)
    assert not b.sim.global_test.passed
    # the weights are the inverse covariance of the control coordinates, so the fit's
    # sigma0^2 Q equals the propagated K (Sigma_l + B Sigma_m B^T) K^T
    # (to 1e-3: B is taken at the first fit's similarity)
    assert np.allclose(np.sqrt(np.diag(a.precision.params_cov)), a.sim.std, rtol=1e-3)


def test_noise_free_strip_to_control_gives_the_true_far_end():
    obs, truth = simulate_strip(5, seed=1)
    obs = replace(obs, sigma=np.full(len(obs.x), NOISE))
    res = orient_strip(obs, focal=152.0, bx=BX, sigma0=1.0, full_cov=True)
    a = _absolute(res, _control(truth))
    far = a.photos()[-1][1]
    assert np.abs(far - truth.centres[-1]).max() < 1e-6
    p = a.precision
    assert p is not None and p.with_model
    # the far end is less precise than the start; without the strip's covariance the
    # model is error-free and only the control's (smaller) part remains
    assert np.all(p.camera_std[-1, :3] > p.camera_std[1, :3])
    b = _absolute(res, _control(truth), with_cov=False)
    assert not b.precision.with_model
    assert np.all(b.precision.camera_std[-1, :3] < p.camera_std[-1, :3])


def test_far_end_photo_std_agree_with_a_monte_carlo():
    """60 seeded runs (image noise 0.005 mm, control noise 0.02 m): the spread of the
    last photo's object-space X, Y, Z, omega, phi, kappa against the predicted std within
    28 % (3 standard errors of a std from 60 runs).  The fit's weights hold the model's
    precision (the same in every run: that of the noise-free strip)."""
    obs0, truth = simulate_strip(5, seed=1)
    first = replace(obs0, sigma=np.full(len(obs0.x), NOISE))
    strip = orient_strip(first, focal=152.0, bx=BX, sigma0=1.0, full_cov=True)
    pred = _absolute(strip, _control(truth))
    sd = pred.precision.camera_std[-1]
    cov = strip.cov[len(strip.models):, len(strip.models):]  # the same weights every run
    rng = np.random.default_rng(1412)
    runs = []
    for _ in range(60):
        o = replace(first, x=obs0.x + rng.normal(0, NOISE, len(obs0.x)),
                    y=obs0.y + rng.normal(0, NOISE, len(obs0.x)))
        r = orient_strip(o, focal=152.0, bx=BX, sigma0=1.0, std=False)
        a = _absolute(r, _control(truth, rng), cov=cov)
        name, c, ang = a.photos()[-1]
        runs.append(np.concatenate([c, ang]))
    ratio = np.std(np.array(runs), axis=0, ddof=1) / sd
    assert np.all(np.abs(ratio - 1) < 0.28), ratio
