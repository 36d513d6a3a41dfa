"""Camera files and the image corrections, each checked on a point computed by hand."""

from __future__ import annotations

import math

import numpy as np
import pytest

from roorient.errors import InputError
from roorient.interior.refine import EARTH_RADIUS, bertram_k, radial_distortion, refine
from roorient.io.camera import Camera, read_camera

GOOD = """\
focal: 152.058
principal_point: [-0.001, 0.002]
fiducial_sigma: 0.003
fiducials:
  "1": [-110.022, -0.255]
  "2": [0.256, -110.021]
radial:
  k: [1.0e-5, -2.0e-9, 0, 0]
decentering: {p1: 1.0e-6, p2: -2.0e-6}
refraction: {flying_height: 3000, terrain_height: 500}
earth_curvature: true
"""


def write(tmp_path, text, name="cam.yaml"):
    p = tmp_path / name
    p.write_text(text)
    return p


def test_reads_every_key(tmp_path):
    cam = read_camera(write(tmp_path, GOOD))
    assert cam.focal == 152.058
    assert cam.principal_point == (-0.001, 0.002)
    assert cam.fiducials == {"1": (-110.022, -0.255), "2": (0.256, -110.021)}
    assert cam.fiducial_lines == {"1": 5, "2": 6}
    assert cam.radial_k == (1e-5, -2e-9, 0.0, 0.0)  # 1.0e-5 is a string to PyYAML
    assert cam.decentering == (1e-6, -2e-6)
    assert cam.refraction == (3000.0, 500.0)
    assert cam.earth_curvature == (3000.0, 500.0)
    assert cam.fiducial_sigma == 0.003


def test_earth_curvature_with_its_own_heights_and_false(tmp_path):
    cam = read_camera(write(tmp_path, "focal: 150\nearth_curvature: {flying_height: 2000, "
                                      "terrain_height: 100}\n"))
    assert cam.earth_curvature == (2000.0, 100.0) and cam.refraction is None
    off = read_camera(write(tmp_path, "focal: 150\nearth_curvature: false\n", "b.yaml"))
    assert off.earth_curvature is None


@pytest.mark.parametrize("text, line, words", [
    ("focal: -1\n", 1, "'focal' is '-1'; expected a positive number"),
    ("principal_point: [0, 0]\n", 1, "no 'focal'"),
    ("focal: 150\nfoo: 1\n", 2, "unknown key 'foo'"),
    ("focal: 150\nprincipal_point: [1]\n", 2, "expected [xp, yp] in mm"),
    ("focal: 150\nfiducials:\n  a: [1, x]\n", 3, "'fiducial a' is 'x'"),
    ("focal: 150\nradial:\n  k: [1, 2]\n", 3, "expected [k0, k1, k2, k3]"),
    ("focal: 150\nradial:\n  k: [0, 0, 0, 0]\n  table: [[1, 0]]\n", 3, "exactly one of"),
    ("focal: 150\nradial:\n  table: [[10, 0], [5, 1]]\n", 3,
     "'table' has radius 5 after radius 10"),
    ("focal: 150\ndecentering: {p1: 1}\n", 2, "needs exactly p1 and p2"),
    ("focal: 150\nrefraction: {flying_height: 100, terrain_height: 500}\n", 2, "not below"),
    ("focal: 150\nearth_curvature: true\n", 2, "which is absent"),
    ("focal: [150\n", 2, "not valid YAML"),
    ("focal: !!python/object:os.system 1\n", 1, "not valid YAML"),
])
def test_bad_camera_files_name_file_and_line(tmp_path, text, line, words):
    p = write(tmp_path, text)
    with pytest.raises(InputError) as e:
        read_camera(p)
    assert e.value.line == line
    assert words in str(e.value)
    assert str(e.value).startswith(f"{p}:{line}: ")
    assert "\n" not in str(e.value)


def test_empty_and_missing_files(tmp_path):
    with pytest.raises(InputError, match="empty"):
        read_camera(write(tmp_path, ""))
    with pytest.raises(InputError, match="no such file"):
        read_camera(tmp_path / "nope.yaml")


def test_a_number_of_too_many_digits_is_an_input_error(tmp_path):
    """The camera file is read by the one YAML reader (io/yaml_guard.compose_file), as strip
    manifests are: PyYAML's int() of 5000 digits was an internal error (exit 70) here."""
    f = tmp_path / "cam.yaml"
    f.write_text("focal: " + "1" * 5000 + "\n")
    with pytest.raises(InputError, match="too many digits; expected a YAML camera file"):
        read_camera(f)


def test_radial_correction_by_hand():
    # x̄ = 30, ȳ = 40 -> r = 50; δr = 50 (1e-4 + 1e-8 * 2500) = 0.00625; Δx = -30 * 0.00625 / 50
    cam = Camera(focal=150.0, principal_point=(1.0, -2.0), radial_k=(1e-4, 1e-8, 0.0, 0.0))
    out = refine(cam, 31.0, 38.0)
    assert out.corrections["radial"][0] == pytest.approx(-0.00375, rel=1e-12)
    assert out.corrections["radial"][1] == pytest.approx(-0.005, rel=1e-12)
    assert out.x == pytest.approx(30.0 - 0.00375, rel=1e-14)
    assert out.y == pytest.approx(40.0 - 0.005, rel=1e-14)


def test_radial_table_by_hand_and_at_the_centre():
    # the Noobeed table: r = 25 lies halfway between 20 (-0.004) and 30 (-0.005)
    tab = ((10, 0.0), (20, -0.004), (30, -0.005), (40, -0.006), (50, -0.003), (60, -0.002),
           (70, 0.001), (80, 0.005), (90, 0.007), (100, 0.008), (110, 0.004))
    cam = Camera(focal=152.058, radial_table=tab)
    assert radial_distortion(cam, 25.0) == pytest.approx(-0.0045, rel=1e-12)
    assert radial_distortion(cam, 120.0) == pytest.approx(0.0, abs=1e-15)  # extended: 0.004-0.004
    out = refine(cam, 15.0, 20.0)  # r = 25: Δx = -15 * (-0.0045) / 25 = +0.0027
    assert out.corrections["radial"][0] == pytest.approx(0.0027, rel=1e-12)
    assert out.corrections["radial"][1] == pytest.approx(0.0036, rel=1e-12)
    centre = refine(cam, 0.0, 0.0)
    assert centre.corrections["radial"][0] == 0.0 and np.isfinite(centre.x)


def test_the_two_radial_forms_agree_where_they_describe_the_same_lens():
    k = (2e-5, -3e-9, 4e-13, -1e-17)
    poly = Camera(focal=150.0, radial_k=k)
    # a linear lens (k1 = k2 = k3 = 0) is described exactly by any table
    lin = Camera(focal=150.0, radial_k=(k[0], 0.0, 0.0, 0.0))
    lin_tab = Camera(focal=150.0, radial_table=tuple((r, k[0] * r) for r in (40.0, 120.0)))
    rng = np.random.default_rng(1)
    x, y = rng.uniform(-100, 100, 50), rng.uniform(-100, 100, 50)
    for a, b in ((lin, lin_tab),):
        ra, rb = refine(a, x, y), refine(b, x, y)
        np.testing.assert_allclose(ra.corrections["radial"][0], rb.corrections["radial"][0],
                                   rtol=1e-12, atol=1e-15)
    # a table of the polynomial at 0.5 mm steps: linear interpolation error <= h^2/8 max|δr''|
    rr = np.arange(0.5, 150.0, 0.5)
    tab = Camera(focal=150.0, radial_table=tuple(zip(rr, radial_distortion(poly, rr))))
    r = np.linspace(0, 149, 1000)
    d2 = np.abs(np.gradient(np.gradient(radial_distortion(poly, r), r), r)).max()
    bound = 0.5 ** 2 / 8 * d2 * 1.01
    rp, rt = refine(poly, x, y), refine(tab, x, y)
    assert np.max(np.abs(rp.corrections["radial"][0] - rt.corrections["radial"][0])) <= bound
    assert np.max(np.abs(rp.corrections["radial"][1] - rt.corrections["radial"][1])) <= bound
    assert bound < 1e-5  # well below a micrometre: the same lens


def test_decentering_by_hand():
    # x̄ = 30, ȳ = 40, r² = 2500; δx = p1 (2500 + 1800) + 2 p2 1200; δy = p2 (2500 + 3200) + ...
    cam = Camera(focal=150.0, decentering=(1e-6, -2e-6))
    out = refine(cam, 30.0, 40.0)
    assert out.corrections["decentering"][0] == pytest.approx(-(4300e-6 - 4800e-6), rel=1e-12)
    assert out.corrections["decentering"][1] == pytest.approx(-(-11400e-6 + 2400e-6), rel=1e-12)


def test_decentering_p3_by_hand(tmp_path):
    # Wolf & Dewitt: delta = (1 + p3 r²) (Brown's terms).  x̄ = 30, ȳ = 40 (the point at
    # (31, 38) with the principal point at (1, -2)), r² = 2500, p3 = 1e-5: factor 1.025;
    # Brown's δx = 1e-6 (2500 + 1800) + 2 (-2e-6) 1200 = -500e-6, δy = -2e-6 (2500 + 3200)
    # + 2 1e-6 1200 = -9000e-6; the corrections are minus the distortions.
    cam = read_camera(write(tmp_path, "focal: 150\nprincipal_point: [1, -2]\n"
                            "decentering: {p1: 1.0e-6, p2: -2.0e-6, p3: 1.0e-5}\n"))
    assert cam.decentering == (1e-6, -2e-6, 1e-5)
    out = refine(cam, 31.0, 38.0)
    assert out.corrections["decentering"][0] == pytest.approx(512.5e-6, rel=1e-12)
    assert out.corrections["decentering"][1] == pytest.approx(9225e-6, rel=1e-12)
    # p3 = 0 is Brown's model, the same as no p3
    zero = refine(Camera(focal=150.0, principal_point=(1.0, -2.0),
                         decentering=(1e-6, -2e-6, 0.0)), 31.0, 38.0)
    assert zero.corrections["decentering"][0] == pytest.approx(500e-6, rel=1e-12)
    assert zero.corrections["decentering"][1] == pytest.approx(9000e-6, rel=1e-12)


def test_decentering_with_an_unknown_key_names_p3(tmp_path):
    with pytest.raises(InputError) as exc:
        read_camera(write(tmp_path, "focal: 150\ndecentering: {p1: 0, p2: 0, p4: 1}\n"))
    assert exc.value.line == 2 and "optionally p3" in str(exc.value)


def test_refraction_by_hand():
    # H = 3 km, h = 0.5 km: K = (7230/241 - 1205/247.25 / 6) 1e-6 = (30 - 0.812268) 1e-6
    k = (2410 * 3 / (9 - 18 + 250) - 2410 * 0.5 / (0.25 - 3 + 250) * 0.5 / 3) * 1e-6
    assert bertram_k(3000.0, 500.0) == pytest.approx(k, rel=1e-14)
    assert k == pytest.approx(29.18773e-6, rel=1e-6)  # 30 - 4.873610/6
    cam = Camera(focal=150.0, refraction=(3000.0, 500.0))
    out = refine(cam, 30.0, 40.0)  # 1 + r²/c² = 1 + 2500/22500
    assert out.corrections["refraction"][0] == pytest.approx(-30 * k * (1 + 1 / 9), rel=1e-12)
    assert out.corrections["refraction"][1] == pytest.approx(-40 * k * (1 + 1 / 9), rel=1e-12)


def test_earth_curvature_by_hand_and_off_by_default():
    cam = Camera(focal=150.0, earth_curvature=(3000.0, 500.0))
    out = refine(cam, 30.0, 40.0)  # outward: +x̄ H' r² / (2 R c²)
    expect = 30 * 2500 * 2500 / (2 * EARTH_RADIUS * 22500)
    assert out.corrections["curvature"][0] == pytest.approx(expect, rel=1e-12)
    assert expect > 0 and math.isclose(EARTH_RADIUS, 6.371e6)
    plain = refine(Camera(focal=150.0, refraction=(3000.0, 500.0)), 30.0, 40.0)
    assert plain.corrections["curvature"][0] == 0.0
