"""--criterion parallax|coplanarity|collinearity: the published Calgary example to its
printed digits, exact recovery by every criterion, the bundle's image residuals."""

from __future__ import annotations

import io
import json

import numpy as np
import pytest
from _orient_data import BX, FOCAL, images, totals
from conftest import run

from roorient.io.images import ImagePair, read_image_pair
from roorient.relative.coplanarity import solve_coplanarity
from roorient.relative.iterate import orient, orient_pair

# Lichti, ENGO 431 relative orientation (/work/shared/reference/README.md, section 1)
CALGARY = """\
# focal: 152.15
# unit: mm
point,x1,y1,x2,y2
30,106.399,90.426,24.848,81.824
40,18.989,93.365,-59.653,88.138
72,70.964,4.907,-15.581,-0.387
127,-0.931,-7.284,-85.407,-8.351
112,9.278,-92.926,-78.81,-92.62
50,98.681,-62.769,8.492,-68.873
"""
PRINTED = {"by": "5.0455", "bz": "2.1725", "omega": "0.4392", "phi": "1.5080",
           "kappa": "3.1575"}
# lower triangle, order bY, bZ, omega, phi, kappa
PRINTED_CORRELATION = [["0.25"], ["-0.99", "-0.25"], ["-0.29", "-0.71", "0.26"],
                       ["0.07", "-0.19", "0.03", "0.03"]]
# point: p_Y = Y_R - Y_L (the slides' sign, opposite to the paper's), X, Y, Z
PRINTED_POINTS = {
    "30": ("0.0030", "108.9302", "92.5786", "-155.7695"),
    "40": ("-0.0020", "19.5304", "96.0258", "-156.4878"),
    "72": ("-0.0087", "71.8751", "4.9657", "-154.1035"),
    "127": ("0.0067", "-0.9473", "-7.4078", "-154.8060"),
    "112": ("-0.0027", "9.6380", "-96.5329", "-158.0535"),
    "50": ("0.0036", "100.4898", "-63.9177", "-154.9389"),
}


def _calgary(criterion: str):
    pair = read_image_pair(io.BytesIO(CALGARY.encode()), name="calgary")
    return orient_pair(pair, bx=92.0, criterion=criterion)


def _fmt(value: float, printed: str) -> str:
    decimals = len(printed.split(".")[1])
    out = f"{value:.{decimals}f}"
    return "0." + "0" * decimals if out == "-0." + "0" * decimals else out


def test_calgary_coplanarity_reproduces_the_printed_elements():
    res = _calgary("coplanarity")
    assert res.converged and res.criterion == "coplanarity"
    rec = res.to_dict(angle_unit="deg")
    assert rec["criterion"] == "coplanarity"
    got = {k: _fmt(rec["elements"][k]["value"], v) for k, v in PRINTED.items()}
    assert got == PRINTED


def test_calgary_coplanarity_reproduces_the_printed_correlation_matrix():
    corr = np.asarray(_calgary("coplanarity").to_dict()["correlation"])
    got = [[_fmt(corr[i, j], PRINTED_CORRELATION[i - 1][j]) for j in range(i)]
           for i in range(1, 5)]
    assert got == PRINTED_CORRELATION


def test_calgary_coplanarity_reproduces_the_printed_parallaxes_and_model_points():
    rec = _calgary("coplanarity").to_dict()
    for row in rec["points"]:
        p_y, X, Y, Z = PRINTED_POINTS[row["point"]]
        # the record's py is the paper's p_y = -(Y_R - Y_L)
        assert _fmt(-row["py"], p_y) == p_y
        assert (_fmt(row["X"], X), _fmt(row["Y"], Y), _fmt(row["Z"], Z)) == (X, Y, Z)


def test_calgary_parallax_criterion_is_not_the_print():
    # the reason for the criterion: eq. (1) iterated is another valid estimator
    rec = _calgary("parallax").to_dict(angle_unit="deg")
    assert _fmt(rec["elements"]["by"]["value"], "5.0445") == "5.0445"
    assert _fmt(rec["elements"]["omega"]["value"], "0.4396") == "0.4396"
    assert rec["criterion"] == "parallax"


@pytest.mark.parametrize("criterion", ["parallax", "coplanarity", "collinearity"])
@pytest.mark.parametrize("truth", [totals(4.0, -3.0, 3.0, -4.0, 5.0),
                                   totals(-6.0, 5.0, -5.0, 3.0, -6.0)])
def test_every_criterion_recovers_an_exact_pair(criterion, truth):
    x1, y1, x2, y2 = images(truth, seed=4, n=12)
    pair = ImagePair(name="p", source=None, points=tuple(str(i) for i in range(12)),
                     x1=x1, y1=y1, x2=x2, y2=y2, sigma=None, focal=FOCAL)
    res = orient_pair(pair, bx=BX, criterion=criterion)
    assert res.converged
    assert np.allclose(res.totals, truth, atol=1e-9)
    assert res.to_dict()["criterion"] == criterion


def _noisy(seed: int, n: int = 30, sigma: float = 0.005):
    truth = totals(3.0, -2.0, 2.0, -1.5, 2.5)
    x1, y1, x2, y2 = images(truth, seed=seed, n=n)
    rng = np.random.default_rng(seed + 100)
    x1, y1, x2, y2 = (c + rng.normal(0, sigma, n) for c in (x1, y1, x2, y2))
    return ImagePair(name="p", source=None, points=tuple(f"P{i}" for i in range(n)),
                     x1=x1, y1=y1, x2=x2, y2=y2, sigma=np.full(n, sigma), focal=FOCAL)


def test_collinearity_record_holds_four_image_residuals_and_their_rms():
    pair = _noisy(7)
    res = orient_pair(pair, bx=BX, criterion="collinearity")
    rec = res.to_dict()
    v = np.array([[p["vx1"], p["vy1"], p["vx2"], p["vy2"]] for p in rec["points"]])
    assert v.shape == (30, 4)
    assert rec["image_rms"]["all"] == pytest.approx(np.sqrt(np.mean(v ** 2)))
    assert rec["image_rms"]["y2"] == pytest.approx(np.sqrt(np.mean(v[:, 3] ** 2)))
    # weighted by sigma = 0.005: m0 is a ratio near 1 (f = 25)
    assert 0.6 < rec["m0"] < 1.4
    # the bundle's residuals: sum over points of v^T v / sigma^2 = m0^2 (N - 5)
    assert np.sum(v ** 2) / 0.005 ** 2 == pytest.approx(rec["m0"] ** 2 * 25)


def test_criteria_agree_to_a_fraction_of_their_std_on_a_noisy_pair():
    pair = _noisy(11)
    par = orient_pair(pair, bx=BX)
    cop = orient_pair(pair, bx=BX, criterion="coplanarity")
    col = orient_pair(pair, bx=BX, criterion="collinearity")
    assert par.std is not None and cop.std is not None and col.std is not None
    for other in (cop, col):
        assert np.all(np.abs(other.totals - par.totals) < 0.2 * par.std)
        assert np.allclose(other.std, par.std, rtol=0.1)


def test_sigma_weighted_coplanarity_is_the_independent_solution():
    pair = _noisy(5)
    cop = orient_pair(pair, bx=BX, criterion="coplanarity")
    ref = solve_coplanarity(pair.x1, pair.y1, pair.x2, pair.y2, focal=FOCAL, bx=BX,
                            sigma=pair.sigma)
    assert np.allclose(cop.totals, ref.totals, atol=1e-10)
    assert cop.to_dict()["weighting"] == "sigma"


def test_cli_criterion_option(tmp_path, capsys):
    import jsonschema

    from roorient.relative.result import record_schema

    f = tmp_path / "calgary.csv"
    f.write_text(CALGARY)
    for criterion in ("coplanarity", "collinearity"):
        code, out, _ = run(["orient", str(f), "--bx", "92", "--criterion", criterion,
                            "--angle-unit", "deg", "--format", "json"], capsys)
        assert code == 0
        rec = json.loads(out)
        jsonschema.validate(rec, record_schema())
        assert rec["criterion"] == criterion and "adjustment" not in rec
    code, _, err = run(["orient", str(f), "--criterion", "bundle"], capsys)
    assert code == 2 and "bundle" in err


def test_library_orient_takes_a_criterion():
    x1, y1, x2, y2 = images(totals(1.0, 1.0, 1.0, 1.0, 1.0), seed=2)
    res = orient(x1, y1, x2, y2, focal=FOCAL, bx=BX)
    assert res.criterion == "parallax"
