"""Issue 12 item 2: the verdict, and no point named when the tests cannot tell the
points apart (f = 1: every |w| is the same)."""

from __future__ import annotations

import json

import numpy as np
import pytest
from conftest import run

from roorient.adjustment.stream import adjust
from roorient.design.layouts import paper_layout
from roorient.design.simulate import simulate

TRUTH = {"db_y": 0.012, "db_z": -0.018, "dkappa": 2e-4, "dphi": -3e-4, "domega": 1.5e-4}
SIGMA = 0.003
NAMES6 = ("PA", "PB", "PC", "PD", "PE", "PF")


def six_with_blunder(k: int, tmp_path=None):
    lay = paper_layout(6, "A", b=90.0, k=80.0, z=150.0, unit="mm")
    sim = simulate(lay, TRUTH, sigma=SIGMA, seed=4)
    m = sim.models[0]
    py = m.py.copy()
    py[k] += 20 * SIGMA
    return m, py


@pytest.mark.parametrize("k", range(6))
def test_six_points_with_a_blunder_name_no_point(k, tmp_path, capsys):
    m, py = six_with_blunder(k)
    res = adjust(m.x, m.y, m.z, py, base=90.0, sigma0=SIGMA, points=NAMES6)
    assert not res.obs_stats.locatable
    rec = res.to_dict()
    assert rec["verdict"]["point"] is None
    assert rec["verdict"]["status"] in ("blunder_suspected", "global_test_failed")
    assert "cannot be located" in rec["verdict"]["text"]
    assert rec["statistics"]["largest"] is None
    assert all("largest" not in r["markers"] for r in rec["residuals"])
    # no marker singles a point out: every residual carries the same tie marker
    assert all("indistinguishable" in r["markers"] for r in rec["residuals"])
    # the CLI: table, JSON, CSV
    path = tmp_path / "six.csv"
    rows = "\n".join(f"{p},{float(x)!r},{float(y)!r},{float(z)!r},{float(v)!r}"
                     for p, x, y, z, v in zip(NAMES6, m.x, m.y, m.z, py))
    path.write_text(f"# base: 90\n# unit: mm\npoint,x,y,z,py\n{rows}\n")
    for fmt in ("table", "jsonl", "csv"):
        for extra in ([], ["-v"]) if fmt == "table" else ([],):
            code, out, _ = run(["adjust", str(path), "--sigma0", str(SIGMA), "--format", fmt,
                                *extra], capsys)
            assert code == 0
            lines = [line for line in out.splitlines() if "│" not in line]
            text = "\n".join(lines) if fmt == "table" else out
            if fmt == "jsonl":
                r = json.loads(out)
                text = json.dumps([r["verdict"], r["statistics"]])
            for name in NAMES6:
                assert name not in text, (fmt, extra, text)
            if fmt == "table":
                assert "largest |" not in out and "at point" not in out
                assert not any("largest" in line.split("│")[-1]
                               for line in out.splitlines() if "│" in line)
    # the plot title
    pytest.importorskip("matplotlib")
    from roorient.plot.data import view_from_result
    from roorient.plot.draw import residual_figure

    fig = residual_figure(view_from_result(res))
    titles = " ".join(ax.get_title() for ax in fig.axes) + fig._suptitle.get_text()
    assert not any(name in titles for name in NAMES6)


def test_ten_sigma_blunder_is_named_with_nine_or_more_points():
    lay = paper_layout(20, "M", b=90.0, k=80.0, z=150.0, unit="mm")
    hits = tries = 0
    for seed in range(3):
        sim = simulate(lay, TRUTH, sigma=SIGMA, seed=100 + seed)
        m = sim.models[0]
        clean = adjust(m.x, m.y, m.z, m.py, base=90.0, sigma0=SIGMA)
        assert clean.verdict["status"] == "accepted" and clean.verdict["point"] is None
        for k in range(lay.n):
            if clean.obs_stats.r[k] < 0.3:
                continue
            py = m.py.copy()
            py[k] += 10 * SIGMA
            res = adjust(m.x, m.y, m.z, py, base=90.0, sigma0=SIGMA, points=lay.points)
            v = res.verdict
            tries += 1
            if v["status"] == "blunder_suspected" and v["point"] == lay.points[k]:
                hits += 1
                assert f"blunder suspected at {lay.points[k]}, about" in v["text"]
                assert "--snoop" in v["text"]
    # power of a 10 sigma blunder at r >= 0.3 (w ~ N(>= 5.5, 1) vs 3.29): above 98 %
    assert tries >= 30 and hits >= 0.9 * tries


def test_blunder_sample_verdict_and_snooped_point_in_the_header(capsys):
    code, out, _ = run(["adjust", "samples/blunder20.csv", "--format", "jsonl"], capsys)
    rec = json.loads(out)
    assert rec["verdict"]["status"] == "blunder_suspected"
    assert rec["verdict"]["point"] == "P07"  # the sample's header: blunder at P07
    code, out, _ = run(["adjust", "samples/blunder20.csv", "--snoop", "--format", "table"],
                       capsys)
    head = out.splitlines()[:4]
    assert any("P07 removed by snooping" in line for line in head), head


def test_verdict_statuses():
    lay = paper_layout(12, "M", b=90.0, k=80.0, z=150.0, unit="mm")
    m = simulate(lay, TRUTH, sigma=SIGMA, seed=1).models[0]
    assert adjust(m.x, m.y, m.z, m.py, base=90.0, sigma0=SIGMA).verdict["status"] == "accepted"
    wrong = adjust(m.x, m.y, m.z, m.py, base=90.0, sigma0=SIGMA / 10).verdict
    assert wrong["status"] in ("global_test_failed", "blunder_suspected")
    five = adjust(m.x[:5], m.y[:5], m.z[:5], m.py[:5], base=90.0)
    assert five.verdict["status"] == "not_testable" and five.verdict["point"] is None
    assert np.isfinite(adjust(m.x, m.y, m.z, m.py, base=90.0).m0)
