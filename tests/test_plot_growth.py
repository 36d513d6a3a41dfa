"""``roorient plot`` of ``design --strip K`` records: the growth of the std along a strip.
The data side (roorient.plot.growth) is tested without matplotlib; the pictures only
when it is installed."""

from __future__ import annotations

import json

import numpy as np
import pytest
from conftest import run

from roorient.errors import InputError
from roorient.plot.growth import growth_exponent, growth_view, power_law


def _doc(capsys, n="6", k="5", *extra):
    code, out, err = run(["design", "--strip", k, "--layout", n, "--sigma0", "0.005",
                          "--unit", "mm", "--format", "json", *extra], capsys)
    assert code == 0, err
    return json.loads(out)


def test_growth_view_reads_the_record(capsys):
    doc = _doc(capsys)
    v = growth_view(doc)
    assert v.n == 6 and v.length_unit == "mm" and v.angle_unit == "rad"
    assert list(v.k) == [1, 2, 3, 4, 5]
    assert np.array_equal(v.centre["sZ"], [r["sZ"] for r in doc["photos"]])
    assert np.array_equal(v.rotation["somega"], [r["somega"] for r in doc["photos"]])
    # the theory of successive connection: heights like k^1.5, rotations like k^0.5
    assert 1.2 < growth_exponent(v.k[1:], v.centre["sZ"][1:]) < 1.8
    assert 0.3 < growth_exponent(v.k, v.rotation["somega"]) < 0.7


def test_power_law_goes_through_the_first_value():
    k = np.array([1.0, 2.0, 4.0])
    assert np.allclose(power_law(k, np.array([3.0, 0, 0]), 1.5), [3.0, 3.0 * 2**1.5, 24.0])
    assert growth_exponent(k, 2.0 * k**0.5) == pytest.approx(0.5)
    assert growth_exponent(k[:1], k[:1]) is None


@pytest.mark.parametrize("bad, message", [
    ({"schema": "roorient/adjust/1"}, "expected 'roorient/design-strip/1'"),
    ({"schema": "roorient/design-strip/1", "photos": []}, "photos holds no rows"),
    ({"schema": "roorient/design-strip/1", "sigma0": 1, "photos": [{"models": 1, "sX": "x"}]},
     "photos[0].sX is 'x'; expected a number"),
])
def test_a_bad_record_is_one_line(bad, message):
    with pytest.raises(InputError) as exc:
        growth_view(bad, source="g.json", line=3)
    assert message in str(exc.value) and "g.json:3" in str(exc.value)


def test_cli_draws_the_growth_of_several_layouts(tmp_path, capsys):
    pytest.importorskip("matplotlib")
    g = tmp_path / "g.jsonl"
    g.write_text("".join(json.dumps(_doc(capsys, n)) + "\n" for n in ("6", "20")))
    out = tmp_path / "growth.svg"
    code, _, err = run(["plot", str(g), "-o", str(out)], capsys)
    assert code == 0, err
    svg = out.read_text()
    for gid in ("growth:6:sZ", "growth:20:sZ", "growth:20:somega", "growth:reference:1.5"):
        assert f'id="{gid}"' in svg, gid
    code, _, err = run(["plot", str(g), "--kind", "sweep", "-o", str(out)], capsys)
    assert code == 2
    code, _, err = run(["plot", str(g), "--show", "mdb", "-o", str(out)], capsys)
    assert code == 2 and "--show" in err


def test_cli_draws_the_target(tmp_path, capsys):
    pytest.importorskip("matplotlib")
    g = tmp_path / "g.json"
    code, out, err = run(["design", "--strip", "4", "--target", "1.0", "--sigma0", "0.005",
                          "--format", "json"], capsys)
    assert code == 0, err
    g.write_text(out)
    png = tmp_path / "growth.png"
    code, _, err = run(["plot", str(g), "-o", str(png)], capsys)
    assert code == 0, err and png.read_bytes()[:4] == b"\x89PNG"
    svg = tmp_path / "growth.svg"
    code, _, err = run(["plot", str(g), "--kind", "growth", "-o", str(svg)], capsys)
    assert code == 0 and 'id="growth:target"' in svg.read_text()


def test_a_strip_record_draws_its_growth_beside_the_prediction(tmp_path, capsys):
    """issue 24: a roorient strip record draws the std of its photos along the strip
    (photos 2..K+1 at k = 1..K), beside design --strip's prediction when both are in the
    file; the view holds the record's numbers."""
    from conftest import SAMPLES

    from roorient.plot.growth import strip_growth_view

    code, out, _ = run(["strip", str(SAMPLES / "strips" / "strip6.csv"), "--format", "json"],
                       capsys)
    assert code == 0
    rec = json.loads(out)
    v = strip_growth_view(rec)
    assert list(v.k) == [1, 2, 3, 4, 5] and v.label == "strip (oriented)"
    assert np.array_equal(v.centre["sZ"], [p["sZ"] for p in rec["photos"][1:]])
    assert np.array_equal(v.rotation["sphi"], [p["sphi"] for p in rec["photos"][1:]])
    pytest.importorskip("matplotlib")
    both = tmp_path / "both.jsonl"
    both.write_text(json.dumps(rec) + "\n" + json.dumps(_doc(capsys, "20")) + "\n")
    svg = tmp_path / "g.svg"
    code, _, err = run(["plot", str(both), "-o", str(svg)], capsys)
    assert code == 0, err
    text = svg.read_text()
    for gid in ("growth:0:sZ", "growth:0:sX", "growth:0:somega", "growth:20:sZ"):
        assert f'id="{gid}"' in text, gid
    assert "strip (oriented): sZ" in text and "N = 20: sZ" in text
    assert "as oriented" in text


def test_a_strip_record_draws_its_centres_with_error_ellipses(tmp_path, capsys):
    """Issue 24: the photos' centres along the strip with their error ellipses."""
    from conftest import SAMPLES

    from roorient.plot.growth import strip_growth_view

    code, out, err = run(["strip", str(SAMPLES / "strips" / "strip6.csv"), "--format",
                          "json"], capsys)
    assert code == 0, err
    doc = json.loads(out)
    view = strip_growth_view(doc)
    assert view.photos == tuple(p["photo"] for p in doc["photos"])
    assert np.array_equal(view.centres[:, 0], [p["X"] for p in doc["photos"]])
    assert np.array_equal(view.centre_std[1:, 1], [p["sY"] for p in doc["photos"][1:]])
    assert np.all(view.centre_std[0] == 0)  # the first photo defines the frame
    pytest.importorskip("matplotlib")
    from roorient.plot.draw import growth_figure

    fig = growth_figure([view])
    ax = fig.axes[2]
    lines = {ln.get_gid(): ln for ln in ax.lines}
    legend = [t.get_text() for t in ax.get_legend().get_texts()]
    factor = float(next(t for t in legend if "error ellipses" in t).split("×")[1])
    last = doc["photos"][-1]
    ell = lines[f"ellipse:{last['photo']}"]
    xs, ys = ell.get_xdata(), ell.get_ydata()
    assert np.ptp(xs) / 2 == pytest.approx(factor * last["sX"], rel=1e-6)
    assert np.ptp(ys) / 2 == pytest.approx(factor * last["sY"], rel=1e-6)
    assert {t.get_gid() for t in ax.texts} == {f"label:{p}" for p in view.photos}
    assert "[mm]" in ax.get_xlabel() and ax.get_title() == "projection centres, plan"
    g = tmp_path / "s.json"
    g.write_text(out)
    svg = tmp_path / "s.svg"
    code, _, err = run(["plot", str(g), "-o", str(svg)], capsys)
    assert code == 0, err
    assert 'id="strip:centres"' in svg.read_text()
