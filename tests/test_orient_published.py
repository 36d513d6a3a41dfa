"""A published data set: the sample pair of Bon A. Dewitt's relative orientation program.

Source: B. A. Dewitt, "Relative orientation program" (relor.c, 1998/2000,
public domain), written for Wolf & Dewitt, *Elements of Photogrammetry*; the
sample data file is printed in the comments at the end of the source (c =
152.113 mm, points a-f, image coordinates in mm).  The program fixes the left
photo (omega = phi = kappa = 0), sets XL of the right photo to the mean
x-parallax and solves omega, phi, kappa, YL, ZL by collinearity.

We found the data but NOT its published answers (the book's worked result was
not available to us), so this test does not compare with printed numbers.
It checks what can be checked without them: the pair converges with the
program's own bx convention, the independent coplanarity solution agrees to
far below the noise level, and the redundancy (N - 5 = 1) is reported.
"""

from __future__ import annotations

import io

import numpy as np

from roorient.io.images import read_image_pair
from roorient.relative.coplanarity import solve_coplanarity
from roorient.relative.iterate import orient_pair

DEWITT = """\
# Dewitt, relor.c sample data (Wolf & Dewitt, Elements of Photogrammetry)
# focal: 152.113
# unit: mm
point;xl;yl;xr;yr
a;-4.878;1.974;-97.920;-2.923
b;89.307;2.709;-1.507;-1.856
c;0.261;84.144;-90.917;78.970
d;90.334;83.843;-1.571;79.470
e;-4.668;-86.821;-100.060;-95.748
f;88.599;-85.274;-0.965;-94.319
"""


def test_dewitt_sample_pair():
    pair = read_image_pair(io.BytesIO(DEWITT.encode()), name="relor.dat")
    assert pair.focal == 152.113 and pair.n == 6
    res = orient_pair(pair)
    assert res.converged and res.n - 5 == 1
    # bx as in relor.c: the mean x-parallax
    assert np.isclose(res.bx, np.mean(pair.x1 - pair.x2))
    cop = solve_coplanarity(pair.x1, pair.y1, pair.x2, pair.y2, focal=152.113, bx=res.bx)
    assert res.std is not None
    assert np.all(np.abs(res.totals - cop.totals) < 0.05 * res.std)
    # a near-vertical pair: small angles, a model at about image scale
    assert np.all(np.abs(np.degrees(res.totals[2:])) < 5)
    assert np.allclose(res.Z, -152.113, rtol=0.02)
