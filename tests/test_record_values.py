"""Issue 15: the bulk encoder writes the very floats of the solution, bit for bit.

Every number of the records of the samples and of a generated strip (a stack of
hundreds of models, so that the bulk path with orjson is taken) is read back and
compared with ``==`` to the float the result object holds (``roorient.result``),
which is computed without the encoder.  Angles are compared in radians (the records
are written in radians here, so no unit factor touches them).
"""

from __future__ import annotations

import json

import numpy as np
import pytest
from conftest import SAMPLES

from roorient.adjustment.stream import adjust_chunks
from roorient.io.parallax import read_models
from roorient.model import ELEMENTS


def generated_strip(path, models=300, points=20, seed=3):
    rng = np.random.default_rng(seed)
    rows = ["# base: 90.0", "# unit: mm", "model,point,x,y,z,py"]
    for m in range(models):
        x = rng.uniform(-5, 95, points)
        y = rng.uniform(-85, 85, points)
        z = 150 + rng.normal(0, 5, points)
        py = rng.normal(0, 0.003, points) + rng.normal(0, 1e-3) * (x - 45)
        rows += [f"M{m:04d},P{j:02d},{float(x[j])!r},{float(y[j])!r},{float(z[j])!r},"
                 f"{float(py[j])!r}" for j in range(points)]
    path.write_text("\n".join(rows) + "\n")
    return path


def same(a, b):
    """Bit for bit: the same float, or null for a non-finite value."""
    b = float(b)
    return a is None and not np.isfinite(b) or a == b and np.isfinite(b)


def check(rec, res):
    assert rec["model"] == res.model
    assert all(same(rec["elements"][k]["value"], res.x[i]) for i, k in enumerate(ELEMENTS))
    assert all(same(rec["base_elements"][k]["value"], res.base_x[i])
               for i, k in enumerate(ELEMENTS))
    assert all(same(rec["corrections"][k], -res.base_x[i]) for i, k in enumerate(ELEMENTS))
    std, bstd = res.std, res.base_std
    assert all(same(rec["elements"][k]["std"], std[i]) for i, k in enumerate(ELEMENTS))
    assert all(same(rec["base_elements"][k]["std"], bstd[i]) for i, k in enumerate(ELEMENTS))
    assert same(rec["m0"], res.m0) and same(rec["condition"], res.condition)
    for j in range(5):
        for k in range(5):
            assert same(rec["cofactor"][j][k], res.Q[j, k])
            assert same(rec["base_cofactor"][j][k], res.base_Q[j, k])
    obs = res.obs_stats
    for i, row in enumerate(rec["residuals"]):
        assert row["point"] == res.points[i]
        assert same(row["v"], res.v[i]) and same(row["weight"], res.weights[i])
        for key in ("r", "w", "t", "blunder", "mdb"):
            assert same(row[key], getattr(obs, key)[i]), key
        for k, name in enumerate(ELEMENTS):
            assert same(row["mdb_effect"][name], obs.effect[i, k])
            assert same(row["mdb_effect_base"][name], obs.base_effect[i, k])


@pytest.mark.parametrize("source", ["samples", "generated"])
def test_every_number_of_the_records_is_the_solution_s_float(source, tmp_path):
    paths = ([SAMPLES / n for n in ("gruber6.csv", "model20.csv", "blunder20.csv",
                                    "strip.csv")] if source == "samples"
             else [generated_strip(tmp_path / "strip.csv")])
    checked = 0
    for path in paths:
        for chunk in adjust_chunks(read_models(str(path), blocks=True), None):
            texts = chunk.records(residuals=True, effects=True)
            for text, res in zip(texts, chunk.results()):
                check(json.loads(text), res)
                checked += 1
    assert checked == (8 if source == "samples" else 300)


def test_clean_rows_is_clean_by_columns():
    """``record.clean_rows`` (the bundle's long lists) follows ``clean``'s rule: floats
    plain, NaN and inf as None, the other columns as they are."""
    import numpy as np

    from roorient.record import clean, clean_rows

    keys = ("point", "n", "X", "sX")
    x = np.array([1.5, np.nan, -np.inf, 2.0])
    s = np.array([np.float32(0.25), 1e300, np.inf, 0.0])
    rows = clean_rows(keys, [["a", "b", "c", "d"], [1, 2, 3, 4]], [x, s])
    expected = clean([{"point": p, "n": n, "X": xv, "sX": sv}
                      for p, n, xv, sv in zip("abcd", [1, 2, 3, 4], x, s)])
    assert rows == expected
    assert rows[1]["X"] is None and rows[2]["X"] is None and rows[2]["sX"] is None
    assert all(type(r["X"]) is float for r in (rows[0], rows[3]))
