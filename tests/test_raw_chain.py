"""The raw chain on a simulated camera and pair: pixels -> interior -> refine -> orient
recovers the pair exactly without noise (1e-9) and within its std with noise."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import parse_jsonl, run

from roorient.interior.raw import interior_of, refine_photos, refined_observations
from roorient.interior.synthetic import FIDUCIALS, raw_pair
from roorient.io.marks import PhotoRows
from roorient.relative.iterate import orient_pair


def _rows(photo, ids, uv):
    u, v = uv
    n = len(u)
    return PhotoRows(photo, "sim.csv", tuple(ids), np.asarray(u), np.asarray(v),
                     tuple(range(2, n + 2)), 2)


def chain(raw, transform="affine"):
    cam = raw.camera
    ios = {p: interior_of(cam, _rows(p, FIDUCIALS, raw.marks[p]), transform=transform)
           for p in ("L", "R")}
    photos = [_rows(p, raw.points, raw.pixels[p]) for p in ("L", "R")]
    left, right = refine_photos(cam, photos, ios, marks_source="marks.csv")
    pair = refined_observations(cam, photos, ios, "marks.csv").pair("L", "R", focal=cam.focal)
    return ios, left, right, orient_pair(pair, bx=raw.bx)


@pytest.mark.parametrize("transform", ["affine", "projective"])
def test_zero_noise_recovers_everything_exactly(transform):
    raw = raw_pair(seed=3)
    ios, left, right, res = chain(raw, transform)
    for p in ("L", "R"):
        np.testing.assert_allclose(ios[p].params[:6], raw.affine[p], rtol=1e-9, atol=1e-9)
    for rp in (left, right):
        x, y = raw.refined[rp.photo]
        assert np.max(np.abs(rp.refined.x - x)) < 1e-9
        assert np.max(np.abs(rp.refined.y - y)) < 1e-9
    assert res.converged
    got = np.array([res.elements[k][0] for k in ("by", "bz", "omega", "phi", "kappa")])
    np.testing.assert_allclose(got, raw.truth, rtol=0, atol=1e-9)


def test_the_corrections_matter():
    """Without the refinement the same data give a different pair: the test can fail."""
    raw = raw_pair(seed=3)
    cam = raw.camera
    from dataclasses import replace

    bare = replace(cam, radial_k=None, decentering=None, refraction=None)
    ios = {p: interior_of(bare, _rows(p, FIDUCIALS, raw.marks[p])) for p in ("L", "R")}
    photos = [_rows(p, raw.points, raw.pixels[p]) for p in ("L", "R")]
    pair = refined_observations(bare, photos, ios, "m").pair("L", "R", focal=cam.focal)
    res = orient_pair(pair, bx=raw.bx)
    got = np.array([res.elements[k][0] for k in ("by", "bz", "omega", "phi", "kappa")])
    assert np.max(np.abs(got - raw.truth)) > 1e-5


def test_with_noise_the_pair_is_recovered_within_its_std():
    z = []
    for seed in range(30):
        raw = raw_pair(seed=seed, n=15, noise_px=0.15)
        _, _, _, res = chain(raw)
        got = np.array([res.elements[k][0] for k in ("by", "bz", "omega", "phi", "kappa")])
        z.append((got - raw.truth) / res.std)
    z = np.array(z)
    # standardised errors: mean 0 and rms about 1 (the interior orientation adds a
    # little correlated noise that the pair's own std does not carry, so allow 1.6)
    assert np.all(np.abs(z.mean(axis=0)) < 3 / np.sqrt(30) * 1.6)
    assert np.all(np.sqrt((z ** 2).mean(axis=0)) < 1.6)
    assert np.all(np.sqrt((z ** 2).mean(axis=0)) > 0.5)


def test_points_in_one_photo_only_are_named():
    raw = raw_pair(seed=1, n=6)
    cam = raw.camera
    photos = [_rows("L", raw.points, raw.pixels["L"]),
              _rows("R", raw.points[:5] + ("X9",), raw.pixels["R"])]
    ios = {p: interior_of(cam, _rows(p, FIDUCIALS, raw.marks[p])) for p in ("L", "R")}
    pair = refined_observations(cam, photos, ios, "m").pair("L", "R", focal=cam.focal)
    assert pair.points == raw.points[:5] and pair.n == 5


def _write_raw(tmp_path, raw):
    marks = ["photo,fiducial,x,y"]
    obs = ["photo,point,x,y"]
    for p in ("L", "R"):
        for fid, u, v in zip(FIDUCIALS, *raw.marks[p]):
            marks.append(f"{p},{fid},{float(u)!r},{float(v)!r}")
        for pt, u, v in zip(raw.points, *raw.pixels[p]):
            obs.append(f"{p},{pt},{float(u)!r},{float(v)!r}")
    cam = raw.camera
    fids = "\n".join(f'  "{k}": [{x!r}, {y!r}]' for k, (x, y) in cam.fiducials.items())
    text = (f"focal: {cam.focal}\nprincipal_point: [{cam.principal_point[0]}, "
            f"{cam.principal_point[1]}]\nfiducials:\n{fids}\nradial:\n  k: "
            f"{list(cam.radial_k)}\ndecentering: {{p1: {cam.decentering[0]}, p2: "
            f"{cam.decentering[1]}}}\nrefraction: {{flying_height: {cam.refraction[0]}, "
            f"terrain_height: {cam.refraction[1]}}}\n")
    (tmp_path / "camera.yaml").write_text(text)
    (tmp_path / "marks.csv").write_text("\n".join(marks) + "\n")
    (tmp_path / "obs.csv").write_text("\n".join(obs) + "\n")


def test_the_commands_give_the_library_chain(tmp_path, capsys):
    raw = raw_pair(seed=4)
    _write_raw(tmp_path, raw)
    code, out, err = run(["refine", str(tmp_path / "obs.csv"), "--camera",
                          str(tmp_path / "camera.yaml"), "--marks", str(tmp_path / "marks.csv"),
                          "--format", "jsonl"], capsys)
    assert code == 0, err
    rows = parse_jsonl(out)
    assert [r["photo"] for r in rows] == ["L"] * 12 + ["R"] * 12
    for p in ("L", "R"):
        x, y = raw.refined[p]
        got = [r for r in rows if r["photo"] == p]
        assert np.max(np.abs(np.array([r["x"] for r in got]) - x)) < 1e-9
        assert np.max(np.abs(np.array([r["y"] for r in got]) - y)) < 1e-9
    code, out, err = run(["interior", str(tmp_path / "marks.csv"), "--camera",
                          str(tmp_path / "camera.yaml"), "--format", "jsonl"], capsys)
    assert code == 0, err
    recs = parse_jsonl(out)
    assert [r["photo"] for r in recs] == ["L", "R"]
    assert recs[0]["parameters"]["a"]["value"] == pytest.approx(raw.affine["L"][0], rel=1e-9)
    assert recs[0]["derived"]["mirrored"] is True  # rows counted downwards


def test_orient_reads_the_long_form_from_raw_pixels(tmp_path, capsys):
    raw = raw_pair(seed=4)
    _write_raw(tmp_path, raw)
    code, out, err = run(["orient", str(tmp_path / "obs.csv"), "--camera",
                          str(tmp_path / "camera.yaml"), "--marks", str(tmp_path / "marks.csv"),
                          "--bx", "90", "--format", "json"], capsys)
    assert code == 0, err
    rec = parse_jsonl(out)[0]
    assert rec["model"] == "L-R" and rec["focal"] == raw.camera.focal
    got = np.array([rec["elements"][k]["value"] for k in ("by", "bz", "omega", "phi", "kappa")])
    np.testing.assert_allclose(got, raw.truth, rtol=0, atol=1e-9)
    # --left/--right swapped: a different (negative-base) pair, refused as such
    code, _, err = run(["orient", str(tmp_path / "obs.csv"), "--camera",
                        str(tmp_path / "camera.yaml"), "--marks", str(tmp_path / "marks.csv"),
                        "--left", "R", "--right", "L"], capsys)
    assert code == 1 and "positive base" in err


def test_orient_long_form_errors_name_file_and_line(tmp_path, capsys):
    raw = raw_pair(seed=4)
    _write_raw(tmp_path, raw)
    obs = tmp_path / "obs.csv"
    base = ["orient", str(obs), "--camera", str(tmp_path / "camera.yaml"), "--marks",
            str(tmp_path / "marks.csv")]
    code, _, err = run(["orient", str(obs), "--transform", "affine"], capsys)
    assert code == 2 and "--transform cannot be used without --marks" in err
    code, _, err = run(base + ["--right", "Q"], capsys)
    assert code == 2 and f"{obs}: has no photo 'Q' (--right)" in err
    lines = obs.read_text().splitlines()
    obs.write_text("\n".join(lines[:-1] + ["R,Z99,1,1"]) + "\n")  # P12 only in L, Z99 only in R
    code, out, err = run(base + ["--format", "json"], capsys)  # the pair is the 11 shared points
    assert code == 0, err
    note = ("pair L-R: 11 points measured in both photos; left out 1 point of photo 'L' and "
            "1 point of photo 'R' not measured in the other")
    assert note in err and note in parse_jsonl(out)[0]["warnings"]
    assert parse_jsonl(out)[0]["n"] == 11
    (tmp_path / "m1.csv").write_text("photo,fiducial,x,y\nL,1,1,1\nL,2,2,2\nL,3,3,1\n")
    code, _, err = run(base[:4] + ["--marks", str(tmp_path / "m1.csv")], capsys)
    assert code == 2 and f"{obs}:" in err and "photo 'R' has no marks in" in err


def test_the_raw_samples_are_what_the_script_writes(tmp_path):
    import runpy
    from pathlib import Path

    root = Path(__file__).resolve().parents[1]
    script = runpy.run_path(str(root / "scripts" / "make_raw_samples.py"))
    script["main"](tmp_path)
    for name in ("camera.yaml", "marks.csv", "obs.csv"):
        assert (tmp_path / name).read_text() == (root / "samples" / "raw" / name).read_text()
