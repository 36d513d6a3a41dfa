"""NIST StRD linear regression data sets through the core solver.

The data and certified values are in tests/data/nist_*.txt, transcribed from
https://www.itl.nist.gov/div898/strd/lls/data/LINKS/DATA/{Norris,Longley}.dat
(each file names the copies it was checked against).  ``solve_stack`` is run
on the regression design matrix with unit weights; with v = A x - l we pass
A = -X and l = -y so that x is the regression coefficient vector (the sign
convention does not matter to least squares, but this makes v the NIST
residual y - X b with the sign flipped).

Digits: the log relative error LRE = -log10(|x - c| / |c|) is asserted per
value, as NIST grades solvers.  The numbers below are what QR (the default)
achieves here with margin; Cholesky of the column-scaled normal matrix loses
about log10(cond) digits on Longley (scaled condition 1.9e9) and is held to
fewer.
"""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pytest

from roorient.solve import solve_stack
from roorient.stats import stack_stats

DATA = Path(__file__).resolve().parent / "data"


def load(name):
    text = (DATA / f"nist_{name}.txt").read_text(encoding="utf-8")
    cert_b, cert_sd, extra = [], [], {}
    for line in text.splitlines():
        m = re.match(r"#\s*certified\s+B\d+\s+(\S+)\s+sd\s+(\S+)", line)
        if m:
            cert_b.append(float(m.group(1)))
            cert_sd.append(float(m.group(2)))
            continue
        m = re.match(r"#\s*certified\s+(residual_\w+)\s+(\S+)", line)
        if m:
            extra[m.group(1)] = float(m.group(2))
    data = np.loadtxt(DATA / f"nist_{name}.txt")
    y = data[:, 0]
    x = np.column_stack([np.ones(len(y)), data[:, 1:]])
    return x, y, np.array(cert_b), np.array(cert_sd), extra


def lre(value, certified):
    err = np.abs(np.asarray(value) - certified) / np.abs(certified)
    return -np.log10(np.maximum(err, 1e-17))


# (data set, method) -> digits required of estimates, standard deviations, residual sd
CASES = [
    # measured here (min LRE of b, sd, s): Norris 12.2 / 13.9 / 14.0 with both methods;
    # Longley QR 10.9 / 12.2 / 12.3, Cholesky 6.9 / 8.1 / 12.3.  Required: one digit less.
    ("norris", "qr", 11, 12, 12),
    ("norris", "cholesky", 11, 12, 12),
    ("longley", "qr", 10, 11, 11),
    ("longley", "cholesky", 6, 7, 11),
]


@pytest.mark.parametrize("name,method,d_b,d_sd,d_s", CASES)
def test_strd(name, method, d_b, d_sd, d_s):
    x, y, cert_b, cert_sd, extra = load(name)
    n, k = x.shape
    assert len(cert_b) == k
    sol = solve_stack(-x, -y, np.ones(n), method=method)
    assert not sol.singular[0]
    f = n - k
    s = np.sqrt(sol.vtpv[0] / f)
    sd = np.sqrt(np.diag(sol.Q[0])) * s
    assert np.all(lre(sol.x[0], cert_b) >= d_b), lre(sol.x[0], cert_b)
    assert np.all(lre(sd, cert_sd) >= d_sd), lre(sd, cert_sd)
    assert lre(s, extra["residual_sd"]) >= d_s
    assert lre(sol.vtpv[0], extra["residual_ss"]) >= d_s
    # the statistics layer on a foreign design: redundancy numbers sum to f.
    # r is formed from Q, whose relative accuracy is about cond * eps (cond of
    # the column-scaled normal matrix: 8 for Norris, 1.9e9 for Longley)
    st = stack_stats(-x[None], np.ones((1, n)), sol.v, sol.Q, sol.vtpv, f)
    tol = max(float(sol.cond[0]), 1.0) * 1e-15 * n
    assert abs(st.r.sum() - f) <= tol
