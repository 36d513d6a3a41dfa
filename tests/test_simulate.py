"""simulate -> adjust round trips: the truth comes back within the predicted std."""

from __future__ import annotations

import io

import numpy as np
import pytest

from roorient import adjust_many, read_models
from roorient.design.layouts import paper_layout
from roorient.design.simulate import parse_truth, simulate
from roorient.design.weights import weight_numbers
from roorient.model import ELEMENTS

TRUTH = {"db_y": 0.012, "db_z": -0.018, "dkappa": 1.2e-4, "dphi": -2.1e-4, "domega": 1.6e-4}


def _roundtrip(sim):
    buf = io.StringIO()
    sim.write_csv(buf)
    text = buf.getvalue()
    models = list(read_models(io.BytesIO(text.encode()), name="sim.csv"))
    return text, models, list(adjust_many(models))


def test_noise_free_is_exact_in_both_frames():
    lay = paper_layout(20, "M")
    for frame in ("base", "centre"):
        sim = simulate(lay, TRUTH, frame=frame, sigma=0.0)
        _, models, (res,) = _roundtrip(sim)
        got = res.base_x if frame == "base" else res.x
        np.testing.assert_allclose(got, [TRUTH[n] for n in ELEMENTS], rtol=1e-6, atol=1e-9)
        meta = models[0].meta
        assert meta["truth_frame"] == frame
        for i, n in enumerate(ELEMENTS):
            assert float(meta[f"truth_{n}"]) == pytest.approx(res.base_x[i], rel=1e-6, abs=1e-9)
            assert float(meta[f"truth_centre_{n}"]) == pytest.approx(res.x[i], rel=1e-6,
                                                                      abs=1e-9)


@pytest.mark.parametrize("relief", [0.0, 15.0])
def test_strip_statistics_match_predicted_std(relief):
    """Standardised errors over K models: mean 0 and variance 1 within 3 MC errors."""
    k_models = 2000
    sigma = 0.003
    lay = paper_layout(20, "M")
    sim = simulate(lay, TRUTH, frame="base", sigma=sigma, relief=relief, seed=11,
                   models=k_models)
    _, models, results = _roundtrip(sim)
    assert len(results) == k_models
    est = np.array([r.base_x for r in results])
    # predicted std from the design (no observations), per model (relief changes z)
    std = np.array([np.sqrt(np.diag(r.base_Q)) * sigma for r in results])
    if relief == 0.0:
        pred = weight_numbers(lay, sigma0=sigma).std(base=True)
        np.testing.assert_allclose(std[0], [pred[n] for n in ELEMENTS], rtol=1e-9)
    truth = np.array([TRUTH[n] for n in ELEMENTS])
    zscore = (est - truth) / std
    mean = zscore.mean(axis=0)
    var = zscore.var(axis=0, ddof=1)
    assert np.all(np.abs(mean) < 3 / np.sqrt(k_models)), mean
    assert np.all(np.abs(var - 1) < 3 * np.sqrt(2 / (k_models - 1))), var
    # m0 estimates sigma: E(m0^2) = sigma^2
    m0sq = np.array([r.m0 for r in results]) ** 2 / sigma**2
    f = 15
    assert abs(m0sq.mean() - 1) < 3 * np.sqrt(2 / f / k_models)


def test_seed_reproducible_and_relief_changes_z():
    lay = paper_layout(12, "M")
    a = simulate(lay, TRUTH, sigma=0.003, seed=5, relief=10.0)
    b = simulate(lay, TRUTH, sigma=0.003, seed=5, relief=10.0)
    np.testing.assert_array_equal(a.models[0].py, b.models[0].py)
    dz = a.models[0].z - lay.z
    assert 0 < np.max(np.abs(dz)) <= 10.0 + 1e-12


def test_parse_truth():
    t = parse_truth("dphi=2,db_y=0.01", angle_factor=1000.0)
    assert t["dphi"] == 0.002 and t["db_y"] == 0.01 and t["domega"] == 0.0
    for bad in ("dphi", "dfoo=1", "dphi=x", "dphi=nan"):
        with pytest.raises(ValueError):
            parse_truth(bad)
