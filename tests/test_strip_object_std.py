"""The object-space std of a strip oriented to ground control: the strip's propagated
covariance carried through the similarity, plus the control fit's own
(roorient.orient.absolute_cov), against a seeded Monte Carlo with known truth."""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from roorient.io.ground import PointTable
from roorient.io.model_input import Camera, ModelInput
from roorient.orient.absolute_result import orient_absolute
from roorient.orient.strip import orient_strip
from roorient.orient.strip_sim import simulate_strip

BX = 92.0
NOISE = 0.005  # mm, image
CTRL = 0.02  # m, control


def _absolute(res, control, with_cov=True):
    ch = res.chained
    cams = tuple(Camera(p, ch.centres[j], ch.rotations[j]) for j, p in enumerate(res.photos))
    model = ModelInput("<sim>", "strip", ch.points, ch.xyz, cams)
    k = len(res.models)
    cov = res.cov[k:, k:] if (with_cov and res.cov is not None) else None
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


def test_noise_free_strip_to_control_gives_the_true_far_end():
    obs, truth = simulate_strip(5, seed=1)
    obs = replace(obs, sigma=np.full(len(obs.x), NOISE))
    res = orient_strip(obs, focal=152.0, bx=BX, sigma0=1.0)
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
    28 % (3 standard errors of a std from 60 runs)."""
    obs0, truth = simulate_strip(5, seed=1)
    first = replace(obs0, sigma=np.full(len(obs0.x), NOISE))
    pred = _absolute(orient_strip(first, focal=152.0, bx=BX, sigma0=1.0), _control(truth))
    sd = pred.precision.camera_std[-1]
    rng = np.random.default_rng(1412)
    runs = []
    for _ in range(60):
        o = replace(first, x=obs0.x + rng.normal(0, NOISE, len(obs0.x)),
                    y=obs0.y + rng.normal(0, NOISE, len(obs0.x)))
        r = orient_strip(o, focal=152.0, bx=BX, sigma0=1.0, std=False)
        a = _absolute(r, _control(truth, rng), with_cov=False)
        name, c, ang = a.photos()[-1]
        runs.append(np.concatenate([c, ang]))
    ratio = np.std(np.array(runs), axis=0, ddof=1) / sd
    assert np.all(np.abs(ratio - 1) < 0.28), ratio
