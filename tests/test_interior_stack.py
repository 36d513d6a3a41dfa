"""The stacked interior orientation (issue 27): every photo of one transform and one number
of fiducials is one stack, and its numbers are those the per-photo loop gave.

``tests/data/interior_before_stack.json`` holds the records that the per-photo loop (before
the stacking, commit ce8a99f) wrote for ``samples/raw/marks.csv`` under ten sets of
options; the stacked command must give every number again within 1e-9 relative (the
covariance's entries relative to sqrt(C_ii C_jj), its off-diagonal ones of a similarity
being zero but for roundoff).  And a stack of many photos gives each photo what it gets
fitted alone (a stack of one), iteration counts included."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest
from conftest import SAMPLES, run

from roorient.errors import ModelError
from roorient.interior.snoop import snoop_stack
from roorient.interior.synthetic import FIDUCIALS, scan_affine, to_pixels
from roorient.interior.transform import fit_interior, fit_stack, photo_marks

BEFORE = json.loads((Path(__file__).parent / "data" / "interior_before_stack.json").read_text())


def _close(a, b, path, bad):
    if isinstance(a, dict):
        assert isinstance(b, dict) and list(a) == list(b), path
        for k in a:
            if k == "covariance" and a[k]["matrix"] is not None:
                ca, cb = np.array(a[k]["matrix"]), np.array(b[k]["matrix"])
                d = np.sqrt(np.outer(np.diag(ca), np.diag(ca)))
                if not np.all(np.abs(ca - cb) <= 1e-9 * d):
                    bad.append(f"{path}.covariance")
            else:
                _close(a[k], b[k], f"{path}.{k}", bad)
    elif isinstance(a, list):
        assert isinstance(b, list) and len(a) == len(b), path
        for i, (x, y) in enumerate(zip(a, b)):
            _close(x, y, f"{path}[{i}]", bad)
    elif isinstance(a, float) and isinstance(b, float):
        if not math.isclose(a, b, rel_tol=1e-9, abs_tol=0.0):
            bad.append(f"{path}: {a!r} != {b!r}")
    elif path.endswith(".source") and isinstance(a, str) and isinstance(b, str) and (
            a.startswith("samples/")):  # the fixture names the sample from the checkout
        if Path(b).resolve() != (SAMPLES.parent / a).resolve():
            bad.append(f"{path}: {a!r} != {b!r}")
    elif a != b:
        bad.append(f"{path}: {a!r} != {b!r}")


@pytest.mark.parametrize("opts", list(BEFORE["records"]))
def test_the_stacked_command_gives_the_numbers_of_the_loop(opts, tmp_path, capsys):
    out = tmp_path / "out.json"
    rc, _, _ = run(["interior", str(SAMPLES / "raw" / "marks.csv"), "--camera",
                    str(SAMPLES / "raw" / "camera.yaml"), *opts.split(), "--format", "json",
                    "-o", str(out)], capsys)
    assert rc == 0
    bad: list[str] = []
    _close(BEFORE["records"][opts], json.loads(out.read_text()), "", bad)
    assert not bad, bad[:5]


def _photos(count, seed=5):
    rng = np.random.default_rng(seed)
    ids = list(FIDUCIALS)
    fid = np.array([FIDUCIALS[f] for f in ids])
    out = []
    for i in range(count):
        aff = scan_affine(0.021 * (1 + rng.uniform(-0.01, 0.01)), rng.uniform(-0.01, 0.01),
                          rng.uniform(-5e-4, 5e-4), 11000.0)
        u, v = to_pixels(aff, fid[:, 0], fid[:, 1])
        u, v = u + rng.normal(0, 0.5, 8), v + rng.normal(0, 0.5, 8)
        if i == 7:
            u[2] += 40.0  # a bad mark for snooping
        sel = slice(4, 8) if i % 3 == 2 else slice(0, 8)
        out.append(photo_marks(u[sel], v[sel], fid[sel, 0], fid[sel, 1], photo=f"P{i}",
                               fiducials=ids[sel], lines=tuple(range(2, 2 + len(ids[sel])))))
    out.append(photo_marks([0.0, 1.0, 2.0, 3.0], [0.0, 1.0, 2.0, 3.0], fid[:4, 0], fid[:4, 1],
                           photo="thin"))  # marks on one line: refused in its own words
    return out


@pytest.mark.parametrize("transform", ["similarity", "affine", "projective"])
@pytest.mark.parametrize("kw", [{}, {"sigma_measured": 0.2, "sigma0": 1.0},
                                {"sigma_fiducial": 0.002, "sigma_measured": 0.3}])
def test_a_stack_gives_every_photo_what_it_gets_alone(transform, kw):
    marks = _photos(30)
    stacked = fit_stack(marks, transform=transform, **kw)
    assert len(stacked) == len(marks)
    for m, res in zip(marks, stacked):
        try:
            alone = fit_interior(m.u, m.v, m.x, m.y, transform=transform, photo=m.photo,
                                 fiducials=m.fiducials, lines=m.lines, **kw)
        except ModelError as exc:
            assert isinstance(res, ModelError) and str(res) == str(exc)
            continue
        assert not isinstance(res, ModelError)
        assert res.iterations == alone.iterations, m.photo
        for name in ("params", "vx", "vy", "cov"):
            a, b = getattr(alone, name), getattr(res, name)
            assert (a is None) == (b is None)
            if a is not None:
                np.testing.assert_allclose(b, a, rtol=1e-9, atol=1e-9 * np.max(np.abs(a)))
        np.testing.assert_allclose(res.stats.w, alone.stats.w, rtol=1e-9)
        assert res.stats.largest == alone.stats.largest
    if transform != "similarity":  # a similarity is determined by two points apart
        assert isinstance(stacked[-1], ModelError) and "one line" in str(stacked[-1])


def test_snooping_a_stack_rejects_what_each_photo_rejects_alone():
    from roorient.interior.snoop import snoop_interior

    marks = _photos(12)[:-1]
    kw = {"sigma_measured": 0.5, "sigma0": 1.0}
    stacked = snoop_stack(marks, **kw)
    assert any(r.rejected for r in stacked)  # the bad mark of P7 is found
    for m, res in zip(marks, stacked):
        alone = snoop_interior(m.u, m.v, m.x, m.y, photo=m.photo, fiducials=m.fiducials,
                               lines=m.lines, **kw)
        assert res.rejected == alone.rejected
        np.testing.assert_allclose(res.params, alone.params, rtol=1e-9)
