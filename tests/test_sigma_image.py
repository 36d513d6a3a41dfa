"""--sigma-image S (issue 24): the std of every image coordinate, given once; each
criterion derives its observations' std from it and sigma0 keeps its meaning (the a
priori std of unit weight, 1 by default with S)."""

from __future__ import annotations

import json
from dataclasses import replace

import numpy as np
import pytest
from _orient_data import images, totals
from conftest import SAMPLES, run

from roorient.errors import InputError
from roorient.io.images import ImagePair
from roorient.relative.iterate import orient_pair

TRUTH = totals(2.5, -1.8, 2.0, -1.5, 3.0)
S = 0.005


def _noisy(seed: int, n: int = 20) -> ImagePair:
    x1, y1, x2, y2 = images(TRUTH, seed=3, n=n)
    e = np.random.default_rng(seed).normal(0.0, S, (4, n))
    return ImagePair("p", None, tuple(f"P{i:02d}" for i in range(n)), x1 + e[0], y1 + e[1],
                     x2 + e[2], y2 + e[3], focal=153.0, unit="mm")


def _write(path, pair: ImagePair):
    rows = "".join(f"{p},{float(a)!r},{float(b)!r},{float(c)!r},{float(d)!r}\n"
                   for p, a, b, c, d in zip(pair.points, pair.x1, pair.y1, pair.x2, pair.y2))
    path.write_text("# focal: 153.0\n# unit: mm\npoint,x1,y1,x2,y2\n" + rows)
    return path


def test_parallax_m0_is_one_with_the_image_std_monte_carlo():
    """Seeded Monte Carlo: with S the parallax criterion's E[m0^2] = 1 (within 3 MC
    standard errors); with S taken for the y-parallax's std it is about 2 (sqrt(2) S)."""
    m2 = np.array([orient_pair(_noisy(seed), bx=90.0, sigma_image=S, std=False).m0 ** 2
                   for seed in range(30)])
    se = m2.std(ddof=1) / np.sqrt(len(m2))
    assert abs(m2.mean() - 1.0) < 3 * se
    unit = np.array([orient_pair(_noisy(seed), bx=90.0, std=False).m0 ** 2
                     for seed in range(30)]) / S ** 2
    assert unit.mean() - 1.0 > 3 * unit.std(ddof=1) / np.sqrt(len(unit))


def test_every_criterion_gets_the_same_m0_ratio_and_passes(tmp_path, capsys):
    f = _write(tmp_path / "clean.csv", _noisy(7, n=30))
    m0 = {}
    for criterion in ("parallax", "coplanarity", "collinearity"):
        code, out, err = run(["orient", str(f), "--bx", "90", "--criterion", criterion,
                              "--sigma-image", str(S), "--format", "json"], capsys)
        assert code == 0, err
        rec = json.loads(out)
        assert rec["sigma0"] == {"value": 1.0, "source": "a priori"}
        assert rec["units"]["m0"].startswith("1 (ratio")
        m0[criterion] = rec["m0"]
        if criterion == "parallax":
            adj = rec["adjustment"]
            assert adj["global_test"]["passed"] is True
            assert adj["verdict"]["status"] == "accepted"
            assert not [r for r in adj["residuals"] if r["outlier"]]
    assert max(m0.values()) / min(m0.values()) < 1.01  # one precision, three criteria


def test_sigma0_as_image_std_fails_and_names_the_slip(tmp_path, capsys):
    """The issue's case: --sigma0 0.005 on clean data with 5 µm noise fails the global
    test; the warning says that --sigma-image is meant."""
    f = _write(tmp_path / "clean.csv", _noisy(7, n=30))
    code, out, err = run(["orient", str(f), "--bx", "90", "--sigma0", str(S), "--format",
                          "json"], capsys)
    rec = json.loads(out)
    assert rec["adjustment"]["global_test"]["passed"] is False
    assert f"give --sigma-image {S:g}" in err and "y-parallax" in err
    code, out, err = run(["orient", str(f), "--bx", "90", "--sigma-image", str(S),
                          "--format", "json"], capsys)
    assert code == 0 and "--sigma-image" not in err


def test_sigma_image_with_a_sigma_column_is_a_usage_error(capsys):
    code, out, err = run(["orient", str(SAMPLES / "orient_pair.csv"), "--sigma-image",
                          "0.005", "--format", "json"], capsys)
    assert code == 2 and out == "" and "sigma column" in err and err.count("\n") == 1
    with pytest.raises(InputError):
        orient_pair(replace(_noisy(1), sigma=np.full(20, S)), bx=90.0, sigma_image=S)


def test_strip_sigma_image_equals_a_sigma_column(tmp_path, capsys):
    """strip6.csv has sigma = 0.005 on every row: the same file without the column and
    with --sigma-image 0.005 gives the same strip, sigma0 = 1 a priori."""
    lines = (SAMPLES / "strips" / "strip6.csv").read_text().splitlines()
    assert all(ln.endswith(",0.005") for ln in lines if ln[:1].isdigit())
    bare = tmp_path / "bare.csv"
    bare.write_text("\n".join(ln if ln.startswith("#") else ln.rsplit(",", 1)[0]
                              for ln in lines) + "\n")
    code, out, _ = run(["strip", str(SAMPLES / "strips" / "strip6.csv"), "--sigma0", "1",
                        "--format", "json"], capsys)
    assert code == 0
    want = json.loads(out)
    code, out, err = run(["strip", str(bare), "--sigma-image", "0.005", "--format", "json"],
                         capsys)
    assert code == 0, err
    got = json.loads(out)
    assert got["sigma0"] == {"value": 1.0, "source": "a priori"}
    for a, b in zip(want["photos"], got["photos"]):
        for k in ("X", "Y", "Z", "sX", "sY", "sZ"):
            assert b[k] == pytest.approx(a[k], rel=1e-9, abs=1e-12)
