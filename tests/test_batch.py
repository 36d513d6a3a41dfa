"""Batches: the fast chunked reader against the careful one, stacked against single,
records against to_dict, chunk boundaries, contiguity, corrupted strips."""

from __future__ import annotations

import json

import numpy as np
import pytest
from conftest import parse_jsonl

from roorient.adjustment import stream as api
from roorient.adjustment.stream import adjust_chunks, adjust_many
from roorient.cli.main import main
from roorient.io import fast as fastcsv
from roorient.io import parallax as rio
from roorient.io.careful import read_careful
from roorient.io.table import stream_lines


def strip_text(n_models=40, seed=3, sizes=(5, 6, 12, 20), sigma=False, base_col=False,
               bad=()):
    """A strip CSV with known elements; ``bad`` = model numbers to corrupt."""
    rng = np.random.default_rng(seed)
    cols = "model,point,x,y,z,py" + (",sigma" if sigma else "") + (",base" if base_col else "")
    out = ["# base: 90.0", "# unit: mm", cols]
    for k in range(n_models):
        n = sizes[k % len(sizes)]
        x = rng.uniform(-5, 95, n)
        y = rng.uniform(-85, 85, n)
        z = 150 + rng.normal(0, 5, n)
        el = rng.normal(0, [0.05, 0.05, 1e-3, 1e-3, 1e-3])
        xd, zd = x.mean(), (z + y * y / z).mean()
        a = np.column_stack([np.ones(n), -y / z, x - xd, y * (x - xd) / z, (z - zd) + y * y / z])
        py = a @ el + rng.normal(0, 0.003, n)
        for j in range(n):
            row = f"M{k:03d},P{j + 1},{x[j]:.4f},{y[j]:.4f},{z[j]:.4f},{py[j]:.5f}"
            if sigma:
                row += f",{rng.uniform(0.002, 0.004):.4f}"
            if base_col:
                row += f",{88 + k % 3:.1f}"
            if k in bad and j == 2:
                row = row.replace(f"{x[j]:.4f}", "x?", 1)
            out.append(row)
    return "\n".join(out) + "\n"


@pytest.fixture
def small_chunks(monkeypatch):
    """Chunks of a few hundred bytes, so that small files take the fast path."""
    monkeypatch.setattr(fastcsv, "FIRST_BYTES", 256)
    monkeypatch.setattr(fastcsv, "CHUNK_BYTES", 700)


def same_models(a, b):
    assert len(a) == len(b)
    for m, n in zip(a, b):
        for f in ("name", "source", "points", "lines", "error", "error_line", "base", "height",
                  "unit", "meta"):
            assert getattr(m, f) == getattr(n, f), (f, m.name)
        for f in ("x", "y", "z", "py", "sigma", "weight"):
            u, v = getattr(m, f), getattr(n, f)
            assert (u is None) == (v is None)
            if u is not None:
                np.testing.assert_array_equal(u, v)


def careful(path):
    warnings: list[str] = []
    with open(path, "rb") as fh:
        return list(read_careful(stream_lines(fh), str(path), warnings)), warnings


@pytest.mark.parametrize("chunk", [64, 301, 700, 5000, 1 << 20])
@pytest.mark.parametrize("kind", ["plain", "sigma", "base", "corrupt"])
def test_fast_reader_equals_careful_reader(tmp_path, monkeypatch, chunk, kind):
    monkeypatch.setattr(fastcsv, "FIRST_BYTES", min(chunk, 256))
    monkeypatch.setattr(fastcsv, "CHUNK_BYTES", chunk)
    text = strip_text(sigma=kind == "sigma", base_col=kind == "base")
    if kind == "corrupt":
        lines = text.splitlines()
        lines[40] = lines[40].replace(",", ",,", 1)      # a field too many
        lines[90] = "# a comment inside the data"
        lines[120] = ""                                  # a blank line
        lines[150] = lines[150].split(",")[0] + ",P1" + lines[150][lines[150].index(",", 5):]
        lines[200] = lines[200].rsplit(",", 1)[0] + ",nan"
        lines[260] = lines[260].replace("M0", "M\u00e9", 1)  # not ASCII
        lines[300] = lines[300].replace(",", "\x0b,", 1)  # a control character
        text = "\n".join(lines) + "\n"
    path = tmp_path / "s.csv"
    path.write_text(text, encoding="utf-8")
    w: list[str] = []
    fast = list(rio.read_models(path, warnings=w))
    ref, w_ref = careful(path)
    same_models(fast, ref)
    assert w == w_ref
    if chunk < 1 << 20 and kind != "corrupt":
        kinds = {type(i).__name__ for i in rio.read_models(path, blocks=True)}
        assert "ParsedBlock" in kinds  # the fast path was taken


@pytest.mark.parametrize("edit", [
    lambda ln: ln.replace(",", "\x0b,", 1),     # a control character after the model id
    lambda ln: ln.replace(",", " ,", 1),         # a space after the model id
    lambda ln: ln + ",",                          # a trailing delimiter
    lambda ln: ln.rsplit(",", 1)[0] + ",1e13",    # a number beyond MAX_MAGNITUDE
    lambda ln: ln.rsplit(",", 1)[0] + ",",        # an empty number
    lambda ln: '"' + ln.replace(",", '",', 1),    # a quoted id
    lambda ln: ln + "\r",                         # a carriage return
])
@pytest.mark.parametrize("row", [300, 303])  # inside a model, the first row of a model
def test_one_anomaly_in_a_fast_chunk(tmp_path, small_chunks, edit, row):
    lines = strip_text(n_models=40, sizes=(12,)).splitlines()
    lines[row] = edit(lines[row])
    path = tmp_path / "s.csv"
    path.write_text("\n".join(lines) + "\n")
    w: list[str] = []
    fast = list(rio.read_models(path, warnings=w))
    ref, w_ref = careful(path)
    same_models(fast, ref)
    assert w == w_ref


@pytest.mark.parametrize("prefix", ["", "strip-07/", "block A strip 7 model ", "x" * 40,
                                    "y" * 70])
def test_long_model_and_point_ids(tmp_path, small_chunks, prefix):
    text = strip_text(n_models=30, sizes=(12,))
    text = text.replace("\nM0", f"\n{prefix}M0").replace(",P", f",{prefix[:20]}P")
    path = tmp_path / "s.csv"
    path.write_text(text)
    same_models(list(rio.read_models(path)), careful(path)[0])
    kinds = {type(i).__name__ for i in rio.read_models(path, blocks=True)}
    assert ("ParsedBlock" in kinds) == (" " not in prefix and len(prefix) < 59)


def test_model_larger_than_a_chunk(tmp_path, monkeypatch):
    monkeypatch.setattr(fastcsv, "FIRST_BYTES", 128)
    monkeypatch.setattr(fastcsv, "CHUNK_BYTES", 100)  # every model spans several chunks
    path = tmp_path / "s.csv"
    path.write_text(strip_text(n_models=12, sizes=(20, 30)))
    same_models(list(rio.read_models(path)), careful(path)[0])


def test_batch_equals_single(tmp_path, small_chunks):
    path = tmp_path / "s.csv"
    path.write_text(strip_text(n_models=30, sigma=True))
    opts = api.AdjustOptions()
    got = list(adjust_many(rio.read_models(path, blocks=True), opts))
    models, _ = careful(path)
    assert len(got) == len(models) == 30
    for r, m in zip(got, models):
        single = api.adjust(m)
        assert r.model == single.model and r.n == single.n
        np.testing.assert_allclose(r.x, single.x, rtol=1e-10, atol=1e-15)
        np.testing.assert_allclose(r.Q, single.Q, rtol=1e-10, atol=1e-18)
        np.testing.assert_allclose(r.base_x, single.base_x, rtol=1e-10, atol=1e-15)
        np.testing.assert_allclose(r.v, single.v, rtol=1e-8, atol=1e-15)
        if single.m0 is None:
            assert r.m0 is None
        else:
            assert r.m0 == pytest.approx(single.m0, rel=1e-10)


@pytest.mark.parametrize("residuals", [False, True])
@pytest.mark.parametrize("args", [
    {}, {"angle_unit": "mgon"}, {"sigma0": 0.003}, {"centre": "base"},
    {"centre": (40.0, 0.0, 150.0)}, {"method": "cholesky"}, {"snoop": True, "sigma0": 0.003},
    {"robust": "huber"}, {"robust": "danish", "snoop": True},
])
def test_stacked_records_equal_each_model_alone(tmp_path, small_chunks, residuals, args,
                                                monkeypatch):
    """The record of every model of a strip (fast blocks, stacks encoded in slices) is
    byte for byte the record of that model adjusted alone (a stack of one)."""
    import roorient.record as record

    monkeypatch.setattr(record, "FULL_SLICE", 3)  # stacks encoded in slices, too
    monkeypatch.setattr(record, "LEAN_SLICE", 4)
    path = tmp_path / "s.csv"
    path.write_text(strip_text(n_models=24, sigma=bool(args)))
    args = dict(args)
    unit = args.pop("angle_unit", "rad")
    opts = api.AdjustOptions(**args)
    chunks = list(adjust_chunks(rio.read_models(path, blocks=True), opts))
    assert any(len(s) > 1 for ch in chunks for s in ch.stacks)  # really stacked
    texts = [t for ch in chunks for t in ch.records(angle_unit=unit, residuals=residuals)]
    models = careful(path)[0]
    assert len(texts) == len(models) == 24
    for text, m in zip(texts, models):
        alone = api.adjust(m, options=opts).to_json(angle_unit=unit, residuals=residuals)
        # the same values bit for bit (a stack's long columns may spell 1e-11 <= |x| <
        # 1e-4 as orjson does, 0.000025 for 2.5e-05: docs/records.md, "Numbers")
        assert json.loads(text) == json.loads(alone)
        ref = api.adjust(m, options=opts).to_dict(angle_unit=unit, residuals=residuals)
        _close(json.loads(text), ref)


def _close(a, b):
    if isinstance(a, dict):
        assert list(a) == list(b)
        for k in a:
            _close(a[k], b[k])
    elif isinstance(a, list):
        assert len(a) == len(b)
        for u, v in zip(a, b):
            _close(u, v)
    elif isinstance(a, float):
        assert a == pytest.approx(b, rel=1e-9, abs=1e-15)
    else:
        assert a == b


def test_folder_of_one_model_files_equals_the_strip(tmp_path, capsys):
    """Each model in a file of its own gives the record it gets inside the strip file
    (but for its source), on the plain and the snooping path."""
    strip = tmp_path / "strip.csv"
    strip.write_text(strip_text(n_models=6, sigma=True))
    folder = tmp_path / "models"
    folder.mkdir()
    for m in careful(strip)[0]:
        rows = [f"{p},{x!r},{y!r},{z!r},{py!r},{s!r},{b!r}" for p, x, y, z, py, s, b in zip(
            m.points, m.x.tolist(), m.y.tolist(), m.z.tolist(), m.py.tolist(),
            m.sigma.tolist(), [m.base] * m.n)]
        pad = "# unit: mm\n" + "# the same line numbers as in the strip\n" * (m.lines[0] - 3)
        (folder / f"{m.name}.csv").write_text(
            pad + "point,x,y,z,py,sigma,base\n" + "\n".join(rows) + "\n")
    for extra in ([], ["--snoop", "--sigma0", "1"]):
        code, out, _ = run(["adjust", str(strip), "--format", "jsonl", *extra], capsys)
        assert code == 0
        whole = parse_jsonl(out)
        code, out, _ = run(["adjust", str(folder), "--format", "jsonl", *extra], capsys)
        assert code == 0
        parts = parse_jsonl(out)
        assert [r["model"] for r in parts] == [r["model"] for r in whole]
        for a, b in zip(parts, whole):
            a.pop("source"), b.pop("source")
            assert json.dumps(a) == json.dumps(b)


def test_folder_of_one_model_files_is_stacked_as_one_chunk(tmp_path):
    """The models of several small files go through the pipeline together (one chunk,
    one stack of the models of equal N), not each file alone: that was a chunk, a stack
    and a record template per file (a folder of 400 one-model files took 3.9 times one
    file of them).  Standard input still ends its chunks at the reader's marks."""
    from roorient.cli import inputs

    strip = tmp_path / "strip.csv"
    strip.write_text(strip_text(n_models=5, sigma=True))
    folder = tmp_path / "models"
    folder.mkdir()
    for m in careful(strip)[0]:
        rows = [f"{p},{x!r},{y!r},{z!r},{py!r},{s!r},{b!r}" for p, x, y, z, py, s, b in zip(
            m.points, m.x.tolist(), m.y.tolist(), m.z.tolist(), m.py.tolist(),
            m.sigma.tolist(), [m.base] * m.n)]
        (folder / f"{m.name}.csv").write_text(
            "point,x,y,z,py,sigma,base\n" + "\n".join(rows) + "\n")
    sources = inputs.expand((str(folder),))
    assert len(sources) == 5
    chunks = list(adjust_chunks(inputs.items(sources, []), api.AdjustOptions()))
    assert len(chunks) == 1 and len(chunks[0].entries) == 5
    one = list(adjust_chunks(inputs.items(sources[:1], []), api.AdjustOptions()))
    assert len(one) == 1 and len(one[0].entries) == 1


def run(args, capsys):
    with pytest.raises(SystemExit) as exc:
        main(args)
    out = capsys.readouterr()
    return exc.value.code, out.out, out.err


def test_chunk_boundary_inside_a_model_gives_the_same_records(tmp_path, capsys, monkeypatch):
    path = tmp_path / "s.csv"
    path.write_text(strip_text(n_models=20, sizes=(7, 13, 20)))
    code, whole, _ = run(["adjust", str(path), "--format", "jsonl"], capsys)
    assert code == 0
    monkeypatch.setattr(fastcsv, "FIRST_BYTES", 64)
    monkeypatch.setattr(fastcsv, "CHUNK_BYTES", 150)  # smaller than one model
    code, tiny, _ = run(["adjust", str(path), "--format", "jsonl"], capsys)
    assert code == 0 and tiny == whole
    assert len(parse_jsonl(tiny)) == 20


def test_corrupted_strip_good_records_plus_failed_records(tmp_path, capsys, small_chunks):
    path = tmp_path / "s.csv"
    path.write_text(strip_text(n_models=30, sizes=(12,), bad={4, 17}))
    code, out, err = run(["adjust", str(path), "--format", "jsonl", "--no-residuals"], capsys)
    assert code == 1
    recs = parse_jsonl(out)
    assert [r["model"] for r in recs] == [f"M{k:03d}" for k in range(30)]
    failed = [r for r in recs if r["status"] == "failed"]
    assert [r["model"] for r in failed] == ["M004", "M017"]
    # the message names the file, the line and the column
    line = 3 + 4 * 12 + 3
    assert failed[0]["line"] == line and f"s.csv:{line}" in failed[0]["error"]
    assert "column 3 ('x')" in failed[0]["error"]
    assert err.count("failed:") == 2 and "Traceback" not in err
    good = [r for r in recs if r["status"] == "ok"]
    assert len(good) == 28 and all("residuals" not in r for r in good)


def test_fail_fast_stops_after_the_first_failure(tmp_path, capsys, small_chunks):
    path = tmp_path / "s.csv"
    path.write_text(strip_text(n_models=30, sizes=(12,), bad={4, 17}))
    code, out, err = run(["adjust", str(path), "--format", "jsonl", "--fail-fast"], capsys)
    recs = parse_jsonl(out)
    assert code == 1 and len(recs) == 5 and recs[-1]["status"] == "failed"
    assert err.count("failed:") == 1


def test_non_contiguous_model_is_a_failed_block_not_merged(tmp_path, capsys, small_chunks):
    text = strip_text(n_models=30, sizes=(12,))
    lines = text.splitlines()
    # the rows of model M025 carry the id of M002 (seen long before, in another chunk)
    lines = [ln.replace("M025,", "M002,") for ln in lines]
    path = tmp_path / "s.csv"
    path.write_text("\n".join(lines) + "\n")
    assert "ParsedBlock" in {type(i).__name__ for i in rio.read_models(path, blocks=True)}
    code, out, _ = run(["adjust", str(path), "--format", "jsonl"], capsys)
    recs = parse_jsonl(out)
    assert code == 1 and len(recs) == 30
    assert [r["model"] for r in recs].count("M002") == 2
    again = recs[25]
    assert again["status"] == "failed" and "appears again" in again["error"]
    # the message points at M002's first rows
    assert "not merged" in again["error"] and f"line {3 + 2 * 12 + 1}" in again["error"]
    assert again["line"] == 3 + 25 * 12 + 1
    assert recs[2]["status"] == "ok" and recs[2]["n"] == 12


def test_summary_flags_the_model_whose_m0_stands_out(tmp_path, capsys):
    text = strip_text(n_models=25, sizes=(12,))
    lines = text.splitlines()
    rng = np.random.default_rng(9)
    for i in range(3 + 7 * 12, 3 + 8 * 12):  # model M007: 20x the noise
        f = lines[i].split(",")
        f[5] = f"{float(f[5]) + rng.normal(0, 0.06):.5f}"
        lines[i] = ",".join(f)
    path = tmp_path / "s.csv"
    path.write_text("\n".join(lines) + "\n")
    code, out, _ = run(["adjust", str(path), "--summary", "--format", "json"], capsys)
    assert code == 0
    doc = json.loads(out)
    assert doc["schema"] == "roorient/strip-summary/1" and len(doc["models"]) == 25
    m0 = np.array([r["m0"] for r in doc["models"]])
    med = np.median(m0)
    mad = np.median(np.abs(m0 - med))
    z = (m0 - med) / (1.4826 * mad)
    expected = [doc["models"][i]["model"] for i in np.flatnonzero(np.abs(z) > 3.5)]
    assert "M007" in expected
    assert [o["model"] for o in doc["strip"]["m0_outliers"]] == expected
    assert "m0 stands out" in doc["models"][7]["flags"]
    # the worst test value is the model's largest |tau| (lean records carry it)
    _, rec_out, _ = run(["adjust", str(path), "--format", "jsonl", "--no-residuals"], capsys)
    recs = parse_jsonl(rec_out)
    for row, rec in zip(doc["models"], recs):
        assert row["worst_test"] == pytest.approx(abs(rec["statistics"]["largest_value"]))
        assert row["worst_point"] == rec["statistics"]["largest"]
        assert row["test"] == "pope_tau"
    assert doc["strip"]["m0"]["median"] == pytest.approx(med)
    dk = [r["dkappa"] for r in doc["models"]]
    assert doc["strip"]["elements"]["dkappa"]["p25"] == pytest.approx(np.percentile(dk, 25))
    code, out, _ = run(["adjust", str(path), "--summary", "--format", "table"], capsys)
    assert code == 0 and "M007" in out and "stands out" in out


def test_summary_reads_test_values_from_records():
    from roorient.adjustment.summary import Summary, worst_test

    rec = {"model": "A", "status": "ok", "n": 6, "m0": 1.0, "redundancy": 1,
           "elements": {}, "residuals": [{"point": "1", "w": 0.5, "test": "tau"},
                                         {"point": "2", "w": -4.2, "test": "tau",
                                          "outlier": True}]}
    assert worst_test(rec) == (4.2, "2", "tau")
    s = Summary()
    s.add(rec)
    row = s.result()["models"][0]
    assert row["worst_test"] == 4.2 and "outlier" in row["flags"]
