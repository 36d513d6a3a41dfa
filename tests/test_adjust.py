"""The adjustment: invariance, round trips, edge cases."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import TRUTH, gruber, random_model

from roorient import GeometryError, ModelError, adjust, adjust_many
from roorient.io.parallax import ParsedModel
from roorient.model import base_centre, predicted_parallax


def relief_model(n=30, seed=0, noise=0.003):
    return random_model(n, seed, noise / 0.003)


def rel(a, b):
    a, b = np.asarray(a), np.asarray(b)
    return np.max(np.abs(a - b)) / max(np.max(np.abs(b)), 1e-300)


def test_rotation_centre_invariance():
    b, x, y, z, py, sigma = relief_model()
    results = [
        adjust(x, y, z, py, base=b, sigma=sigma, centre=c)
        for c in ("diagonal", "base", (12.0, -30.0, 75.0))
    ]
    ref = results[0]
    for r in results[1:]:
        assert rel(r.base_x, ref.base_x) < 1e-9
        assert rel(r.v, ref.v) < 1e-9
        assert r.m0 == pytest.approx(ref.m0, rel=1e-9)
        assert rel(r.base_Q, ref.base_Q) < 1e-9
    # the centred elements differ (the centre matters) but the angles do not
    assert rel(results[1].x[2:], ref.x[2:]) < 1e-9
    assert abs(results[1].x[0] - ref.x[0]) > 1e-4


def test_diagonal_centre_decorrelates():
    b, x, y, z, py, sigma = relief_model()
    r_diag = adjust(x, y, z, py, base=b, sigma=sigma)
    r_base = adjust(x, y, z, py, base=b, sigma=sigma, centre="base")
    assert r_diag.max_correlation < r_base.max_correlation
    # the first row of the weighted normal matrix vanishes in a3 and a5
    n = np.linalg.inv(r_diag.Q)
    assert abs(n[0, 2]) < 1e-8 * np.sqrt(n[0, 0] * n[2, 2])
    assert abs(n[0, 4]) < 1e-8 * np.sqrt(n[0, 0] * n[4, 4])


def test_exact_round_trip_with_relief_and_weights():
    b, x, y, z, py, sigma = relief_model(noise=0.0)
    r = adjust(x, y, z, py, base=b, sigma=sigma)
    np.testing.assert_allclose(r.base_x, TRUTH, rtol=1e-9, atol=1e-14)
    assert r.m0 < 1e-9


def test_noisy_round_trip_within_predicted_std():
    b, x, y, z, py, sigma = relief_model(noise=0.003, seed=11)
    r = adjust(x, y, z, py, base=b, sigma=sigma, sigma0=1.0)
    z_scores = (r.base_x - TRUTH) / r.base_std
    assert np.all(np.abs(z_scores) < 4.0), z_scores
    assert r.sigma0_source == "a priori"


def test_qr_and_cholesky_agree():
    b, x, y, z, py, sigma = relief_model(seed=3)
    r1 = adjust(x, y, z, py, base=b, sigma=sigma, method="qr")
    r2 = adjust(x, y, z, py, base=b, sigma=sigma, method="cholesky")
    assert rel(r1.x, r2.x) < 1e-9
    assert rel(r1.Q, r2.Q) < 1e-8


def test_against_numpy_lstsq():
    b, x, y, z, py, sigma = relief_model(seed=4)
    r = adjust(x, y, z, py, base=b, sigma=sigma, centre="base")
    from roorient.model import design_matrix

    a = design_matrix(x, y, z, base_centre(b))
    w = 1 / sigma
    sol, *_ = np.linalg.lstsq(a * w[:, None], py * w, rcond=None)
    assert rel(r.x, sol) < 1e-9


def test_n5_exact_solution():
    x = np.array([0.0, 90.0, 0.0, 90.0, 45.0])
    y = np.array([80.0, 80.0, -80.0, -80.0, 0.0])
    z = np.array([150.0, 152.0, 149.0, 151.0, 155.0])
    py = predicted_parallax(TRUTH, x, y, z, base_centre(90.0))
    r = adjust(x, y, z, py, base=90.0)
    assert r.redundancy == 0 and r.m0 is None and r.std is None
    np.testing.assert_allclose(r.base_x, TRUTH, rtol=1e-9)
    r2 = adjust(x, y, z, py, base=90.0, sigma0=0.003)
    assert r2.std is not None and np.all(r2.std > 0)
    assert r2.to_dict()["elements"]["dphi"]["std"] > 0


def test_fewer_than_five_points():
    x, y = gruber()
    with pytest.raises(ModelError, match="has 4 points; expected at least 5"):
        adjust(x[:4], y[:4], 150.0, np.zeros(4), base=90.0)


def test_singular_geometry_names_the_element():
    x = np.linspace(0, 90, 8)
    y = np.full(8, 40.0)
    with pytest.raises(GeometryError, match=r"not determined: all points lie on one line y = 40"):
        adjust(x, y, 150.0, np.zeros(8), base=90.0)
    with pytest.raises(GeometryError, match=r"on one line x = 45"):
        adjust(np.full(8, 45.0), np.linspace(-80, 80, 8), 150.0, np.zeros(8), base=90.0)


def test_points_at_one_distance_from_base_on_flat_terrain():
    x = np.array([0, 30, 60, 90, 0, 30, 60, 90.0])
    y = np.array([80, 80, 80, 80, -80, -80, -80, -80.0])
    with pytest.raises(GeometryError, match="dω|db_y"):
        adjust(x, y, 150.0, np.zeros(8), base=90.0)


def test_adjust_many_equals_single_and_isolates_failures():
    models = []
    for i in range(7):
        b, x, y, z, py, sigma = relief_model(n=10 + i % 3, seed=20 + i)
        models.append(ParsedModel(name=f"M{i}", source=None,
                                  points=tuple(str(j) for j in range(len(x))),
                                  x=x, y=y, z=z, py=py, sigma=sigma, base=b))
    bad = ParsedModel(name="bad", source=None, points=("1", "2", "3"), x=np.zeros(3),
                      y=np.zeros(3), z=np.ones(3), py=np.zeros(3), base=90.0)
    models.insert(3, bad)
    out = list(adjust_many(models, chunk=3))
    assert [r.model for r in out] == [m.name for m in models]
    assert out[3].status == "failed" and "3 points" in out[3].to_dict()["error"]
    for m, r in zip(models, out):
        if m.name == "bad":
            continue
        single = adjust(m)
        assert rel(r.base_x, single.base_x) < 1e-12 and r.m0 == pytest.approx(single.m0)


def test_result_is_frozen():
    b, x, y, z, py, sigma = relief_model()
    r = adjust(x, y, z, py, base=b)
    with pytest.raises(AttributeError):
        r.m0 = 1.0  # type: ignore[misc]
    with pytest.raises(ValueError):
        r.x[0] = 1.0


def test_nearly_degenerate_layout_is_not_hidden_by_column_scaling():
    """Points 1 nm off the base line: scaling the columns to unit length would make the
    system look well conditioned; the reference sizes of the columns catch it."""
    x = np.array([0.0, 90.0, 0.0, 90.0, 45.0, 45.0])
    y = np.array([1e-9, 1e-9, -1e-9, -1e-9, 1e-9, -1e-9])
    with pytest.raises(GeometryError, match="db_z, dφ and dω are not determined"):
        adjust(x, y, 150.0, np.full(6, 0.01), base=90.0)
    # a genuine but narrow layout (2 mm across in a 90 mm model) is still adjusted
    r = adjust(x, np.array([1.0, 1.0, -1.0, -1.0, 0.0, 0.5]), 150.0,
               np.linspace(0, 0.01, 6), base=90.0)
    assert r.status == "ok" and np.isfinite(r.m0)


def test_batch_path_catches_the_same_near_degeneracy(tmp_path, capsys):
    """The stacked batch path (many models of equal N) uses the same check."""
    import json

    from conftest import run

    rows = ["# base: 90", "# height: 150", "model,x,y,py"]
    good = [(0, 80), (90, 80), (0, -80), (90, -80), (45, 0), (0, 0)]
    bad = [(0, 1e-9), (90, 1e-9), (0, -1e-9), (90, -1e-9), (45, 1e-9), (45, -1e-9)]
    for m in range(40):
        for x, y in (bad if m == 17 else good):
            rows.append(f"M{m},{x},{y},{0.001 * ((x + y + m) % 7)}")
    f = tmp_path / "strip.csv"
    f.write_text("\n".join(rows) + "\n")
    code, out, err = run(["adjust", str(f), "--no-residuals"], capsys)
    recs = [json.loads(line) for line in out.splitlines()]
    assert code == 1 and len(recs) == 40
    assert [r["model"] for r in recs if r["status"] == "failed"] == ["M17"]
    assert "not determined" in recs[17]["error"]
