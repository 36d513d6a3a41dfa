"""`roorient plot` and roorient.plot.draw: files, artists, reliability, no-matplotlib."""

from __future__ import annotations

import json
import subprocess
import sys
import xml.etree.ElementTree as ET

import numpy as np
import pytest
from conftest import SAMPLES, parse_jsonl, run, write_csv
from plot_fixtures import png_size, sweep_document, write_sweep

pytest.importorskip("matplotlib")

from roorient.adjustment.stream import AdjustOptions, adjust_many, prepare  # noqa: E402
from roorient.io.parallax import read_models  # noqa: E402
from roorient.plot import draw as plotting  # noqa: E402


def view_of(sample: str = "model20.csv", index: int = 0, py_shift: dict | None = None):
    """Adjust a sample as the CLI does and return (record, view)."""
    models = list(read_models(SAMPLES / sample))
    m = models[index]
    if py_shift:
        py = m.py.copy()
        for i, dv in py_shift.items():
            py[i] += dv
        from dataclasses import replace

        m = replace(m, py=py)
    opts = AdjustOptions()
    (res,) = list(adjust_many([m], opts))
    rec = res.to_dict()
    prep = prepare(m, opts)
    coords = {p: (x, y, z) for p, x, y, z in zip(prep.points, prep.x, prep.y, prep.z)}
    return rec, plotting.view_from_record(rec, coords)


def artists(fig, kind):
    ax = fig.axes[0]
    if kind == "arrows":
        return [p for p in ax.patches if (p.get_gid() or "").startswith("residual:")]
    return [c for c in ax.collections if c.get_gid() == kind]


# --------------------------------------------------------------- the library


def test_library_and_adjust_never_import_matplotlib():
    code = (
        "import sys\n"
        "import roorient, roorient.plot.draw\n"
        "from roorient import adjust, read_models\n"
        f"for m in read_models({str(SAMPLES / 'model20.csv')!r}): adjust(m)\n"
        "from roorient.cli.main import main\n"
        "try:\n"
        f"    main(['adjust', {str(SAMPLES / 'strip.csv')!r}, '--format', 'jsonl'])\n"
        "except SystemExit as e:\n"
        "    assert e.code == 0, e.code\n"
        "bad = sorted(k for k in sys.modules if k.split('.')[0] == 'matplotlib')\n"
        "print(bad, file=sys.stderr)\n"
        "sys.exit(1 if bad else 0)\n"
    )
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert proc.returncode == 0, proc.stderr


def test_no_module_but_plotting_imports_matplotlib():
    code = (
        "import importlib, pkgutil, sys, roorient\n"
        "for m in pkgutil.walk_packages(roorient.__path__, 'roorient.'):\n"
        "    if m.name != 'roorient.__main__':  # that one runs the CLI\n"
        "        importlib.import_module(m.name)\n"
        "bad = sorted(k for k in sys.modules if k.split('.')[0] == 'matplotlib')\n"
        "print(bad, file=sys.stderr)\n"
        "sys.exit(1 if bad else 0)\n"
    )
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert proc.returncode == 0, proc.stderr
    import re
    from pathlib import Path

    import roorient

    users = sorted(p.name for p in Path(roorient.__file__).parent.rglob("*.py")
                   if re.search(r"^\s*(import|from)\s+matplotlib", p.read_text("utf-8"),
                                re.M))
    assert users == ["canvas.py", "draw.py"]


def test_one_arrow_per_point_along_y_to_the_stated_scale():
    rec, view = view_of()
    fig = plotting.residual_figure(view)
    arrows = artists(fig, "arrows")
    assert sorted(a.get_gid() for a in arrows) == sorted(f"residual:{p}" for p in view.points)
    s = plotting.arrow_scale(view)
    by_id = {r["point"]: r["v"] for r in rec["residuals"]}
    for a in arrows:
        (x0, y0), (x1, y1) = a._posA_posB
        pid = a.get_gid().split(":", 1)[1]
        i = view.points.index(pid)
        assert (x0, y0) == (view.x[i], view.y[i])
        assert x1 == x0  # along y only
        assert y1 - y0 == pytest.approx(by_id[pid] * s, rel=1e-12)
    # the scale is stated in the legend: "1 µm = <s/1000> mm"
    texts = [t.get_text() for t in fig.legends[0].get_texts()]
    assert any(f"1 µm = {s / 1000:g} mm" in t for t in texts), texts
    # plan view from above: +y (right of the flight) runs down the page
    lo, hi = fig.axes[0].get_ylim()
    assert lo > hi
    # the sample has no blunder: nothing is marked
    assert not any(e["outlier"] for e in rec["residuals"])
    assert artists(fig, "outliers") == [] and artists(fig, "weak") == []


def test_explicit_scale_and_the_largest_arrow_fits_the_model():
    _, view = view_of()
    s = plotting.arrow_scale(view)
    longest = float(np.max(np.abs(view.v))) * s
    extent = max(view.base, float(np.ptp(view.y)))
    assert 0.04 * extent < longest <= 0.2 * extent * (1 + 1e-9)
    fig = plotting.residual_figure(view, scale=1234.0)
    a = artists(fig, "arrows")[0]
    (_, y0), (_, y1) = a._posA_posB
    i = view.points.index(a.get_gid().split(":", 1)[1])
    assert y1 - y0 == pytest.approx(view.v[i] * 1234.0)


def test_one_marker_per_flagged_point():
    rec, _ = view_of()
    n = rec["n"]
    flagged_out = {1, 7}
    flagged_weak = {0, 4, 9}
    flagged_unc = {12}
    for i, e in enumerate(rec["residuals"]):  # the statistics fields of issue 4, set here
        e.update(r=0.5, w=0.0, test="baarda_w", mdb=0.01, outlier=i in flagged_out,
                 markers=(["outlier"] if i in flagged_out else [])
                 + (["weak"] if i in flagged_weak else [])
                 + (["uncontrolled"] if i in flagged_unc else []))
    models = list(read_models(SAMPLES / "model20.csv"))
    prep = prepare(models[0], AdjustOptions())
    coords = {p: (x, y, z) for p, x, y, z in zip(prep.points, prep.x, prep.y, prep.z)}
    view = plotting.view_from_record(rec, coords)
    fig = plotting.residual_figure(view)
    assert len(artists(fig, "arrows")) == n
    (outl,) = artists(fig, "outliers")
    (weak,) = artists(fig, "weak")
    (unc,) = artists(fig, "uncontrolled")
    np.testing.assert_array_equal(unc.get_offsets(), [(view.x[12], view.y[12])])
    np.testing.assert_array_equal(outl.get_offsets(),
                                  [(view.x[i], view.y[i]) for i in sorted(flagged_out)])
    np.testing.assert_array_equal(weak.get_offsets(),
                                  [(view.x[i], view.y[i]) for i in sorted(flagged_weak)])


def test_redundancy_numbers_against_an_independent_hat_matrix():
    rec, view = view_of()
    r = plotting.redundancy_numbers(view)
    # independent: H = B (BᵀB)⁻¹ Bᵀ with B = √P A, about the base centre this time
    from roorient.model import design_matrix

    a = design_matrix(view.x, view.y, view.z, np.array([view.base, 0.0, 0.0]))
    bm = a * np.sqrt(view.p)[:, None]
    qq, _ = np.linalg.qr(bm)
    expected = 1.0 - np.sum(qq * qq, axis=1)
    np.testing.assert_allclose(r, expected, atol=1e-10)
    assert np.sum(r) == pytest.approx(rec["redundancy"], abs=1e-9)
    # the same without the record's r: computed from the cofactor
    from dataclasses import replace

    np.testing.assert_allclose(plotting.redundancy_numbers(replace(view, r=None)), expected,
                               atol=1e-10)
    fig = plotting.layout_figure(view, "r")
    (pts,) = artists(fig, "points")
    np.testing.assert_allclose(pts.get_array(), r)
    assert len(pts.get_offsets()) == view.n


def test_mdb_is_delta0_sigma_over_root_pr():
    from dataclasses import replace
    from statistics import NormalDist

    _, view = view_of()
    mdb, d0, a0, b0, relative = plotting.minimal_detectable_bias(view)
    assert (a0, b0) == (0.001, 0.80)

    # δ0 = z(1 - α0/2) + z(β): the normal probabilities hold
    phi = NormalDist().cdf
    assert phi(d0 - 3.2905267314918945) == pytest.approx(0.80, abs=1e-6)
    assert 2 * (1 - phi(d0 - NormalDist().inv_cdf(0.80))) == pytest.approx(0.001, rel=1e-6)
    assert d0 == pytest.approx(4.13, abs=0.005)  # the value the statistics issue quotes
    assert not relative
    r = plotting.redundancy_numbers(view)
    np.testing.assert_allclose(mdb * np.sqrt(view.p * r) / view.sigma0, d0)
    # computed (no MDB in the record, or other levels) by the same formula
    bare = replace(view, mdb=None)
    np.testing.assert_allclose(plotting.minimal_detectable_bias(bare)[0], mdb, rtol=1e-12)
    mdb2, d02, *_ = plotting.minimal_detectable_bias(view, alpha0=0.01, beta=0.9)
    assert d02 == pytest.approx(NormalDist().inv_cdf(0.995) + NormalDist().inv_cdf(0.9))
    np.testing.assert_allclose(mdb2 * np.sqrt(view.p * r) / view.sigma0, d02)
    # a plan without sigma0: in units of sigma0
    plan = plotting.layout_view("p", view.x, view.y, view.z, view.base, view.points, view.p)
    m3, d03, _, _, rel3 = plotting.minimal_detectable_bias(plan)
    assert rel3
    np.testing.assert_allclose(m3 * np.sqrt(view.p * r), d03)
    fig = plotting.layout_figure(view, "mdb")
    (pts,) = artists(fig, "points")
    np.testing.assert_allclose(pts.get_array(), mdb * 1e3)  # mm -> µm


def test_planned_layout_has_the_same_reliability_as_the_measured_one():
    # Q and r do not depend on the parallaxes: a layout CSV without py gives
    # the r of the adjusted file with the same points and sigmas
    _, measured = view_of()
    planned = plotting.layout_view("p", measured.x, measured.y, measured.z, measured.base,
                                   measured.points, measured.p)
    np.testing.assert_allclose(plotting.redundancy_numbers(planned),
                               plotting.redundancy_numbers(measured), atol=1e-10)
    assert not planned.measured and planned.v is None


def test_sweep_figure_draws_the_four_coefficients_against_t():
    doc = sweep_document(6)
    fig = plotting.sweep_figure(doc)
    lines = {ln.get_gid(): ln for ln in fig.axes[0].lines
             if (ln.get_gid() or "").startswith("sweep:")}
    assert set(lines) == {"sweep:a_bz", "sweep:a_kappa", "sweep:a_phi", "sweep:a_omega"}
    t = [s["t"] for s in doc["steps"]]
    for key, line in lines.items():
        name = key.split(":")[1]
        np.testing.assert_allclose(line.get_xdata(), t)
        np.testing.assert_allclose(line.get_ydata(), [s[name] for s in doc["steps"]])
    assert fig.axes[0].get_xlabel() and fig.axes[0].get_ylabel() and fig.legends == []
    assert fig.axes[0].get_legend() is not None


# ------------------------------------------------------------- the command


def test_png_of_the_expected_size(tmp_path, capsys):
    out = tmp_path / "r.png"
    code, stdout, err = run(["plot", str(SAMPLES / "model20.csv"), "-o", str(out)], capsys)
    assert code == 0, err
    assert stdout == "" and err == ""
    w, h = png_size(out)
    assert (w, h) == (round(plotting.FIGSIZE[0] * plotting.DPI),
                      round(plotting.FIGSIZE[1] * plotting.DPI))
    out2 = tmp_path / "small.png"
    code, _, _ = run(["plot", str(SAMPLES / "gruber6.csv"), "-o", str(out2), "--dpi", "40"],
                     capsys)
    assert code == 0
    assert png_size(out2) == (round(plotting.FIGSIZE[0] * 40), round(plotting.FIGSIZE[1] * 40))


def test_svg_parses_and_has_the_figure_size(tmp_path, capsys):
    out = tmp_path / "layout.SVG"
    code, _, err = run(["plot", str(SAMPLES / "model20.csv"), "--kind", "layout", "-o",
                        str(out)], capsys)
    assert code == 0, err
    root = ET.parse(out).getroot()
    assert root.tag.endswith("}svg") or root.tag == "svg"
    assert float(root.get("width").removesuffix("pt")) == pytest.approx(plotting.FIGSIZE[0] * 72)
    assert float(root.get("height").removesuffix("pt")) == pytest.approx(
        plotting.FIGSIZE[1] * 72)


def test_unknown_extension_is_a_one_line_usage_error(tmp_path, capsys):
    code, out, err = run(["plot", str(SAMPLES / "model20.csv"), "-o", str(tmp_path / "r.jpg")],
                         capsys)
    assert code == 2 and out == ""
    assert err.count("\n") == 1 and ".jpg" in err and ".png or .svg" in err
    assert not list(tmp_path.iterdir())
    code, _, err = run(["plot", str(SAMPLES / "model20.csv")], capsys)
    assert code == 2 and "-o FILE" in err


def test_strip_needs_per_model_and_writes_one_picture_each(tmp_path, capsys):
    code, _, err = run(["plot", str(SAMPLES / "strip.csv"), "-o", str(tmp_path / "s.png")],
                       capsys)
    assert code == 2 and "5 models" in err and "--per-model" in err
    folder = tmp_path / "pics"
    code, out, err = run(["plot", str(SAMPLES / "strip.csv"), "--per-model", str(folder),
                          "--format", "svg"], capsys)
    assert code == 0, err
    names = sorted(p.name for p in folder.iterdir())
    assert names == [f"M0{i}.svg" for i in range(1, 6)]
    assert out.split() == [str(folder / n) for n in names]
    code, _, _ = run(["plot", str(SAMPLES / "strip.csv"), "--model", "M03", "-o",
                      str(tmp_path / "m3.png")], capsys)
    assert code == 0 and png_size(tmp_path / "m3.png")[0] > 0


def test_safe_file_names():
    from roorient.cli.plot import safe_name

    assert safe_name("M01") == "M01"
    assert safe_name("../../etc/passwd") == "etc_passwd"
    assert safe_name("strip 3/model:7") == "strip_3_model_7"
    assert safe_name("...") == "model"
    assert "/" not in safe_name("a/b\\c") and "\\" not in safe_name("a/b\\c")


def test_duplicate_safe_names_do_not_overwrite(tmp_path, capsys):
    rows = ["model,point,x,y,py,base"]
    for mid in ("a/b", "a_b"):
        for i, (x, y) in enumerate([(0, 0), (90, 0), (0, 80), (90, 80), (0, -80), (90, -80)]):
            rows.append(f"{mid},{i + 1},{x},{y},{0.001 * (i % 3)},90")
    src = write_csv(tmp_path / "two.csv", "# height: 152\n" + "\n".join(rows) + "\n")
    code, out, err = run(["plot", str(src), "--per-model", str(tmp_path / "d")], capsys)
    assert code == 0, err
    assert sorted(p.name for p in (tmp_path / "d").iterdir()) == ["a_b-2.png", "a_b.png"]


def test_from_adjust_json_and_jsonl(tmp_path, capsys):
    rec_csv, view_csv = view_of("strip.csv", index=1)
    code, out, _ = run(["adjust", str(SAMPLES / "strip.csv"), "--format", "jsonl"], capsys)
    assert code == 0
    jl = tmp_path / "strip.jsonl"
    jl.write_text(out)
    folder = tmp_path / "pics"
    code, out, err = run(["plot", str(jl), "--per-model", str(folder)], capsys)
    assert code == 0, err
    assert len(list(folder.iterdir())) == 5
    # the JSON record and the CSV give the same picture data
    rec = parse_jsonl(jl.read_text())[1]
    view = plotting.view_from_record(rec, {p: (x, y, z) for p, x, y, z in zip(
        view_csv.points, view_csv.x, view_csv.y, view_csv.z)})
    np.testing.assert_allclose(view.v, view_csv.v)
    # a JSON document, coordinates found through the record's source
    code, out, _ = run(["adjust", str(SAMPLES / "model20.csv"), "--format", "json"], capsys)
    doc = tmp_path / "m20.json"
    doc.write_text(out)
    code, _, err = run(["plot", str(doc), "-o", str(tmp_path / "m20.png")], capsys)
    assert code == 0, err
    # lean records cannot be drawn: one line, exit 2
    code, out, _ = run(["adjust", str(SAMPLES / "model20.csv"), "--no-residuals"], capsys)
    lean = tmp_path / "lean.jsonl"
    lean.write_text(out)
    code, _, err = run(["plot", str(lean), "-o", str(tmp_path / "x.png")], capsys)
    assert code == 2 and err.count("\n") == 1 and "no residuals" in err


def test_json_without_reachable_coordinates_says_what_to_do(tmp_path, capsys):
    rec, _ = view_of()
    rec["source"] = str(tmp_path / "gone.csv")
    f = tmp_path / "r.jsonl"
    f.write_text(json.dumps(rec) + "\n")
    code, _, err = run(["plot", str(f), "-o", str(tmp_path / "x.png")], capsys)
    assert code == 2 and "--coords" in err and err.count("\n") == 1
    code, _, err = run(["plot", str(f), "--coords", str(SAMPLES / "model20.csv"), "-o",
                        str(tmp_path / "x.png")], capsys)
    assert code == 0, err


def test_planned_layout_csv(tmp_path, capsys):
    x = [0, 30, 60, 90] * 3
    y = [80] * 4 + [0] * 4 + [-80] * 4
    text = "# base: 90\n# height: 152\n# unit: mm\npoint,x,y\n" + "".join(
        f"L{i + 1},{a},{b}\n" for i, (a, b) in enumerate(zip(x, y)))
    src = write_csv(tmp_path / "plan.csv", text)
    out = tmp_path / "plan.png"
    code, _, err = run(["plot", str(src), "-o", str(out), "--show", "mdb", "--sigma0", "0.003"],
                       capsys)
    assert code == 0, err
    assert png_size(out)[0] > 0
    no_base = write_csv(tmp_path / "nobase.csv", text.replace("# base: 90\n", ""))
    code, _, err = run(["plot", str(no_base), "-o", str(out)], capsys)
    assert code == 2 and "no base" in err and err.count("\n") == 1
    code, _, err = run(["plot", str(src), "--kind", "residuals", "-o", str(out)], capsys)
    assert code == 2 and "no py column" in err


def test_sweep_json_end_to_end(tmp_path, capsys):
    src = write_sweep(tmp_path / "sweep.json")
    out = tmp_path / "fig2.png"
    code, _, err = run(["plot", str(src), "-o", str(out)], capsys)
    assert code == 0, err
    assert png_size(out) == (round(plotting.SWEEP_FIGSIZE[0] * plotting.DPI),
                             round(plotting.SWEEP_FIGSIZE[1] * plotting.DPI))
    code, _, err = run(["plot", str(src), "--kind", "layout", "-o", str(out)], capsys)
    assert code == 2 and "sweep" in err


def test_failure_never_damages_an_existing_file(tmp_path, capsys, monkeypatch):
    target = tmp_path / "keep.png"
    target.write_bytes(b"precious")
    bad = write_csv(tmp_path / "bad.csv", "# base: 90\n# height: 152\npoint,x,y,py\n1,0,0,x\n")
    code, _, err = run(["plot", str(bad), "-o", str(target)], capsys)
    assert code == 1 and "no model could be drawn" in err
    assert target.read_bytes() == b"precious"

    from matplotlib.figure import Figure

    def broken(self, *a, **k):
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(Figure, "savefig", broken)
    code, _, err = run(["plot", str(SAMPLES / "model20.csv"), "-o", str(target)], capsys)
    assert code == 2 and err.count("\n") == 1 and "No space left on device" in err
    assert target.read_bytes() == b"precious"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["bad.csv", "keep.png"]
    monkeypatch.undo()
    code, _, err = run(["plot", str(SAMPLES / "model20.csv"), "-o",
                        str(tmp_path / "nowhere" / "r.png")], capsys)
    assert code == 2 and "does not exist" in err and err.count("\n") == 1


def test_missing_matplotlib_is_one_line(tmp_path, capsys, monkeypatch):
    for name in list(sys.modules):
        if name == "matplotlib" or name.startswith("matplotlib."):
            monkeypatch.delitem(sys.modules, name)
    monkeypatch.setitem(sys.modules, "matplotlib", None)  # import matplotlib -> ImportError
    out = tmp_path / "r.png"
    code, stdout, err = run(["plot", str(SAMPLES / "model20.csv"), "-o", str(out)], capsys)
    assert code == 2 and stdout == ""
    # both spellings: from the package index, and in a checkout (issue 12)
    assert err == ("roorient: error: plotting needs matplotlib: pip install 'roorient[plot]' "
                   "(in a checkout of roorient: pip install '.[plot]')\n")
    assert not out.exists()
    with pytest.raises(plotting.PlottingUnavailable):
        plotting.new_figure()


def test_layout_from_an_adjust_record(tmp_path, capsys):
    code, out, _ = run(["adjust", str(SAMPLES / "model20.csv")], capsys)
    f = tmp_path / "m20.jsonl"
    f.write_text(out)
    png = tmp_path / "layout.png"
    code, _, err = run(["plot", str(f), "--kind", "layout", "-o", str(png)], capsys)
    assert code == 0, err
    assert png_size(png) == (round(plotting.FIGSIZE[0] * plotting.DPI),
                             round(plotting.FIGSIZE[1] * plotting.DPI))
    # the record's cofactor and the CSV's adjustment give the same r
    _, view_csv = view_of()
    rec = parse_jsonl(out)[0]
    view = plotting.view_from_record(rec, {p: (x, y, z) for p, x, y, z in zip(
        view_csv.points, view_csv.x, view_csv.y, view_csv.z)})
    np.testing.assert_allclose(plotting.redundancy_numbers(view),
                               plotting.redundancy_numbers(view_csv), atol=1e-12)


def test_a_real_blunder_is_marked_where_it_is(tmp_path):
    # 30 µm added to P07 (sigma 4 µm): the adjustment's statistics flag it,
    # and the picture marks exactly that point
    rec, view = view_of(py_shift={6: 0.030})
    flagged = [e["point"] for e in rec["residuals"] if e["outlier"]]
    assert flagged == ["P07"]
    fig = plotting.residual_figure(view)
    (outl,) = artists(fig, "outliers")
    i = view.points.index("P07")
    np.testing.assert_array_equal(outl.get_offsets(), [(view.x[i], view.y[i])])
    assert len(artists(fig, "arrows")) == view.n
    assert "largest |τ|" in fig.axes[0].get_title() and "point P07" in fig.axes[0].get_title()


def test_rejected_observations_are_crossed_out():
    # the record of a snooped adjustment lists the rejected readings apart
    # (issue 4's "rejected"); the picture crosses them out and draws no arrow
    rec, full = view_of()
    gone = rec["residuals"].pop(6)
    rec["n"] -= 1
    rec["rejected"] = [{"point": gone["point"], "v": gone["v"]}]
    coords = {p: (x, y, z) for p, x, y, z in zip(full.points, full.x, full.y, full.z)}
    view = plotting.view_from_record(rec, coords)
    fig = plotting.residual_figure(view)
    assert len(artists(fig, "arrows")) == full.n - 1
    (rej,) = artists(fig, "rejected")
    np.testing.assert_array_equal(rej.get_offsets(), [(full.x[6], full.y[6])])


def test_a_failed_model_in_a_strip_is_reported_and_skipped(tmp_path, capsys):
    text = (SAMPLES / "strip.csv").read_text().splitlines()
    # break one row of M02: its model fails, the others are drawn
    bad = [ln.replace("0.000000,80.000000", "x,80.000000", 1) if ln.startswith("M02,0201")
           else ln for ln in text]
    src = write_csv(tmp_path / "strip.csv", "\n".join(bad) + "\n")
    folder = tmp_path / "pics"
    code, out, err = run(["plot", str(src), "--per-model", str(folder)], capsys)
    assert code == 1
    assert sorted(p.name for p in folder.iterdir()) == ["M01.png", "M03.png", "M04.png",
                                                        "M05.png"]
    assert "M02" in err and err.count("\n") == 1
    code, _, err = run(["plot", str(src), "--model", "M02", "-o", str(tmp_path / "x.png")],
                       capsys)
    assert code == 2 and "no model 'M02'" in err


def test_paper_layouts(tmp_path, capsys):
    from roorient.design.layouts import paper_layout

    out = tmp_path / "n20.png"
    code, _, err = run(["plot", "--layout", "20", "--case", "M", "--show", "mdb", "--sigma0",
                        "0.003", "-o", str(out)], capsys)
    assert code == 0, err
    assert png_size(out)[0] > 0
    lay = paper_layout(6, "A")
    view = plotting.layout_view("g6", lay.x, lay.y, lay.z, lay.base, lay.points)
    r = plotting.redundancy_numbers(view)
    assert np.sum(r) == pytest.approx(1.0, abs=1e-12)  # f = 1
    fig = plotting.layout_figure(view)
    (pts,) = artists(fig, "points")
    assert len(pts.get_offsets()) == 6
    code, _, err = run(["plot", "--layout", "20", str(SAMPLES / "model20.csv"), "-o",
                        str(out)], capsys)
    assert code == 2 and "--layout" in err


def test_design_sweep_end_to_end(tmp_path, capsys):
    from plot_fixtures import coefficients, section2_twenty

    doc_path = tmp_path / "sweep.json"
    code, _, err = run(["design", "--sweep", "--steps", "6", "--format", "json", "-o",
                        str(doc_path)], capsys)
    assert code == 0, err
    doc = json.loads(doc_path.read_text())
    # the design helper's numbers agree with the layouts built here
    for step in doc["steps"]:
        x, y = section2_twenty(doc["b"], doc["k"], doc["z"], step["t"])
        mine = coefficients(x, y, doc["b"], doc["k"], doc["z"])
        for key in ("a_bz", "a_kappa", "a_phi", "a_omega"):
            assert step[key] == pytest.approx(mine[key], rel=1e-9)
    fig = plotting.sweep_figure(doc)
    for key in ("a_bz", "a_kappa", "a_phi", "a_omega"):
        (line,) = [ln for ln in fig.axes[0].lines if ln.get_gid() == f"sweep:{key}"]
        np.testing.assert_allclose(line.get_ydata(), [s[key] for s in doc["steps"]])
    # the interior extreme the sweep reports is drawn where it says
    marked = [ln.get_gid() for ln in fig.axes[0].lines if (ln.get_gid() or "").startswith(
        "extreme:")]
    interior = [k for k, v in doc["extremes"].items() if v.startswith("interior")]
    assert sorted(marked) == sorted(f"extreme:{k}" for k in interior)
    out = tmp_path / "fig2.svg"
    code, _, err = run(["plot", str(doc_path), "-o", str(out)], capsys)
    assert code == 0, err
    assert ET.parse(out).getroot().tag.endswith("svg")


def test_records_without_statistics_mark_nothing():
    # an adjust record of before the statistics (or another producer): no markers
    rec, full = view_of(py_shift={6: 0.030})
    for e in rec["residuals"]:
        for key in ("r", "w", "test", "t", "blunder", "mdb", "outlier", "markers",
                    "mdb_effect", "mdb_effect_base"):
            e.pop(key, None)
    rec.pop("statistics", None)
    coords = {p: (x, y, z) for p, x, y, z in zip(full.points, full.x, full.y, full.z)}
    view = plotting.view_from_record(rec, coords)
    assert view.outlier is None and view.weak is None and view.r is None
    fig = plotting.residual_figure(view)
    assert len(artists(fig, "arrows")) == view.n
    assert not any(artists(fig, k) for k in ("outliers", "weak", "uncontrolled"))
    np.testing.assert_allclose(plotting.redundancy_numbers(view),
                               plotting.redundancy_numbers(full), atol=1e-10)


def test_snooping_from_the_csv_crosses_out_the_blunder(tmp_path, capsys):
    src = SAMPLES / "blunder20.csv"
    out = tmp_path / "snooped.png"
    code, _, err = run(["plot", str(src), "--snoop", "-o", str(out)], capsys)
    assert code == 0, err
    code, jl, _ = run(["adjust", str(src), "--snoop", "--format", "jsonl"], capsys)
    rec = parse_jsonl(jl)[0]
    assert [r["point"] for r in rec["rejected"]] == ["P07"]
    models = list(read_models(src))
    prep = prepare(models[0], AdjustOptions())
    coords = {p: (x, y, z) for p, x, y, z in zip(prep.points, prep.x, prep.y, prep.z)}
    fig = plotting.residual_figure(plotting.view_from_record(rec, coords))
    (rej,) = artists(fig, "rejected")
    i = prep.points.index("P07")
    np.testing.assert_array_equal(rej.get_offsets(), [(prep.x[i], prep.y[i])])
    assert len(artists(fig, "arrows")) == 19
