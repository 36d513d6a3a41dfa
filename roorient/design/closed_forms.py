"""The paper's closed forms (11), (12) and (14)-(19), an independent witness.

Nothing here calls ``roorient.model``: the diagonal elements of A^T A are
written out as in the paper, for the symmetric layouts of section 2 (see
``roorient.design.layouts``) on flat terrain (every point at the same z), about the
centre x_d = b/2, y_d = 0 and z_d of eq. (11).  For those layouts A^T A is
exactly diagonal, so Q_ii = 1 / (sum a_i a_i), eq. (13).

Departures from the print (derived by summing the layout, and checked against
the numeric weight numbers in tests/test_design_closed_forms.py):

(12) sum a3a3: "e/3 (2e - e')" is e/3 (2e + e') (reading notes).
(12) sum a5a5: the last term is printed "- n/N (2k(k-d) + 1/3 d(2d+d')^2)";
     the square belongs to the whole bracket: - n/N (2k(k-d) + d(2d+d')/3)^2.
     (It is 4n/N * S2^2 with S2 = k(k-d) + d(2d+d')/6, the mean of y^2 over an
     area; sum a5a5 = (sum y^4 - (sum y^2)^2 / N) / z^2.)  The print also
     breaks the first bracket over three lines; read as one bracket
     4n/z^2 (k^4 - 2dk^3 + ... + d(2d+d')(3d^2+3dd'-d'^2)/30 - n/N (...)^2).
(17) (42 points) sum a5a5, printed 36/z^2 (k^4/7 + 26/7 k^3 d + 13/14 k^2 d^2
     - 11/14 k d^2 = 25/148 d^4): from (12) with d' = d/2, n = 9, N = 42 it is
     36/z^2 (k^4/7 - 2/7 k^3 d + 13/14 k^2 d^2 - 11/14 k d^3 + 23/112 d^4):
     "26/7" is -2/7, "k d^2" is k d^3, "=" is "+", "25/148" is 23/112.
(17) z_d: "6k(k+d)" is 6k(k-d) (from (11); the numeric centre agrees).
(18) (110 points) sum a5a5: printed coefficients 0.091, -0.182, 0.887,
     -0.910, 0.144; from (12) with d' = d/4, n = 25, N = 110 they are
     1/11, -2/11, 29/44, -25/44 and 531/1920 - 45/352, i.e. 0.0909,
     -0.1818, 0.6591, -0.5682, 0.1487.
     The k^4 and k^3 d terms agree with the print; the k^2 d^2, k d^3 and
     d^4 terms do not (not a rounding: 0.887 vs 0.659).
(19) sum a3a3: "N/z" is N/2 and "2/3 e^2" is 2/3 e (reading notes).
(19) z_d: printed z + 2nk(k-d) / ((2n + sqrt(n)) z); (11) with d' -> 0 and
     cols = sqrt(n) gives z + 2n (k(k-d) + d^2/3) / ((2n + sqrt(n)) z): the
     print drops the d^2/3 term (the paper calls it approximate).
(20) the scan lost the square roots: the left sides are sqrt(Q_ii) ("the
     radicals of the weight numbers"), as the N = 6 row of Table 1 confirms.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

#: names of the diagonal sums, as in eq. (12)
SUMS = ("a1a1", "a2a2", "a3a3", "a4a4", "a5a5")


@dataclass(frozen=True)
class Sums:
    """Diagonal of A^T A (eq. 12) and the centre z_d (eq. 11)."""

    a1a1: float
    a2a2: float
    a3a3: float
    a4a4: float
    a5a5: float
    z_d: float

    def q(self) -> dict[str, float]:
        """Weight numbers Q_ii = 1 / sum a_i a_i (eq. 13)."""
        inv = [1.0 / s if s > 0 else math.inf for s in
               (self.a1a1, self.a2a2, self.a3a3, self.a4a4, self.a5a5)]
        return dict(zip(("db_y", "db_z", "dkappa", "dphi", "domega"), inv))

    def coefficients(self, b: float, k: float, z: float) -> dict[str, float]:
        """a_bz, a_kappa, a_phi, a_omega of eq. (20)."""
        q = self.q()
        return {
            "a_bz": math.sqrt(q["db_z"]) * k / z,
            "a_kappa": math.sqrt(q["dkappa"]) * b,
            "a_phi": math.sqrt(q["dphi"]) * k * b / z,
            "a_omega": math.sqrt(q["domega"]) * k * k / z,
        }


def general(b: float, k: float, d: float, e: float, d_prime: float, e_prime: float,
            z: float, rows: int, cols: int) -> Sums:
    """Eq. (11) and (12), corrected (module docstring), for rows x cols per area.

    ``rows = d/d' + 1`` and ``cols = e/e' + 1`` are passed as counts so that a
    shrunk area (d = 0 with several coincident rows, case A) is expressible.
    """
    n = rows * cols
    big_n = 4 * n + 2 * cols
    dp, ep = d_prime, e_prime
    s2 = k * (k - d) + d / 6.0 * (2 * d + dp)  # mean of y^2 over an area
    fx = e / 3.0 * (2 * e + ep) - b * e + b * b / 2.0  # 2 * mean of (x - b/2)^2
    m4 = (k**4 - 2 * d * k**3 + d * k * k * (2 * d + dp) - d * d * k * (d + dp)
          + d * (2 * d + dp) * (3 * d * d + 3 * d * dp - dp * dp) / 30.0)
    a5 = 4 * n / z**2 * (m4 - n / big_n * (2 * k * (k - d) + d * (2 * d + dp) / 3.0) ** 2)
    z_d = z + (2 * n * k * (k - d) + n * d * (2 * d + dp) / 3.0) / ((2 * n + cols) * z)
    return Sums(
        a1a1=float(big_n),
        a2a2=4.0 / z**2 * n * s2,
        a3a3=big_n / 2.0 * fx,
        a4a4=2.0 / z**2 * n * s2 * fx,
        a5a5=a5,
        z_d=z_d,
    )


def special(n_points: int, b: float, k: float, d: float, e: float, z: float) -> Sums:
    """The paper's special cases (14)-(18), as corrected in the module docstring.

    (14) N = 6 uses d = e = 0 as the paper does; the others take the area
    extents d, e with the spacings of sections 2.2-2.5.
    """
    h = k - d
    if n_points == 6:  # (14)
        return Sums(6.0, 4 * k * k / z**2, 1.5 * b * b, k * k * b * b / z**2,
                    4.0 / 3.0 * k**4 / z**2, z + 2.0 / 3.0 * k * k / z)
    if n_points == 12:  # (15), d = d' = 0, e' = e
        fx = b * b / 2 - e * (b - e)
        return Sums(12.0, 8 * k * k / z**2, 6 * fx, 4 * k * k / z**2 * fx,
                    8.0 / 3.0 * k**4 / z**2, z + 2.0 / 3.0 * k * k / z)
    if n_points == 20:  # (16), d = d', e = e'
        s = k * h + d * d / 2
        fx = b * b / 2 - e * (b - e)
        a5 = 8 / (5 * z**2) * (k * k * (3 * k * k - 2 * h * h) + h * h * (3 * h * h - 2 * k * k))
        return Sums(20.0, 16 / z**2 * s, 10 * fx, 8 / z**2 * s * fx, a5,
                    z + (4 * k * h + 2 * d * d) / (5 * z))
    if n_points == 42:  # (17), d' = d/2, e' = e/2 (printed "d/z; e/z")
        s = k * h + 5.0 / 12.0 * d * d
        fx = b * b / 2 - e * (b - 5.0 / 6.0 * e)
        a5 = 36 / z**2 * (k**4 / 7 - 2.0 / 7.0 * k**3 * d + 13.0 / 14.0 * k * k * d * d
                          - 11.0 / 14.0 * k * d**3 + 23.0 / 112.0 * d**4)
        return Sums(42.0, 36 / z**2 * s, 21 * fx, 18 / z**2 * s * fx, a5,
                    z + (6 * k * h + 2.5 * d * d) / (7 * z))
    if n_points == 110:  # (18), d' = d/4, e' = e/4
        s = k * h + 3.0 / 8.0 * d * d
        fx = b * b / 2 - e * (b - 0.75 * e)
        c4 = 531.0 / 1920.0 - 10.0 / 11.0 * 9.0 / 64.0
        a5 = 100 / z**2 * (k**4 / 11 - 2.0 / 11.0 * k**3 * d + 29.0 / 44.0 * k * k * d * d
                           - 25.0 / 44.0 * k * d**3 + c4 * d**4)
        return Sums(110.0, 100 / z**2 * s, 55 * fx, 50 / z**2 * s * fx, a5,
                    z + (10 * k * h + 15.0 / 4.0 * d * d) / (11 * z))
    raise ValueError(f"N = {n_points}; the paper gives special cases for 6, 12, 20, 42, 110")


def special_as_printed_a5a5(n_points: int, k: float, d: float, z: float) -> float:
    """Sum a5a5 of (17) and (18) with the printed coefficients (for comparison only).

    (17) is read with "=" as "+" and "k d^2" as "k d^3" (otherwise it is not
    homogeneous in length); everything else as printed.
    """
    if n_points == 42:
        return 36 / z**2 * (k**4 / 7 + 26.0 / 7.0 * k**3 * d + 13.0 / 14.0 * k * k * d * d
                            - 11.0 / 14.0 * k * d**3 + 25.0 / 148.0 * d**4)
    if n_points == 110:
        return 100 / z**2 * (0.091 * k**4 - 0.182 * k**3 * d + 0.887 * k * k * d * d
                             - 0.910 * d**3 * k + 0.144 * d**4)
    raise ValueError("only (17) and (18) print rounded or garbled a5a5 coefficients")


def asymptotic(n: float, big_n: float, b: float, k: float, d: float, e: float,
               z: float) -> Sums:
    """Eq. (19), N -> infinity with d' = e' = 0, as corrected (module docstring).

    ``n`` points per area, ``big_n`` in all (N = 4n + 2 sqrt(n) when the areas
    have as many rows as columns).  z_d uses the corrected form with d^2/3.
    """
    s = k * (k - d) + d * d / 3.0
    fx = b * b / 2 - e * (b - 2.0 / 3.0 * e)
    a5 = 4 * n / z**2 * (k**4 - 2 * d * k**3 + 2 * d * d * k * k - d**3 * k + d**4 / 5.0
                         - n / big_n * (2 * k * (k - d) + 2.0 / 3.0 * d * d) ** 2)
    z_d = z + 2 * n * s / ((2 * n + math.sqrt(n)) * z)
    return Sums(big_n, 4 * n / z**2 * s, big_n / 2 * fx, 2 * n / z**2 * s * fx, a5, z_d)


def asymptotic_forms(d_over_k: float, e_over_b: float) -> dict[str, tuple[float, str]]:
    """The N -> infinity coefficients of Table 1's last row, from (19).

    Returns {a_i: (coefficient, denominator)}; a_i = coefficient / denominator.
    a_bz = 1/sqrt(4 s) / sqrt(n), a_kappa = 1/sqrt(fx/2) / sqrt(N),
    a_phi = 1/sqrt(2 s fx) / sqrt(n), a_omega = 1/sqrt(4 m4) / sqrt(n (1 - g n/N))
    with s = 1 - t + t^2/3, fx = 1/2 - u + 2u^2/3, m4 = 1 - 2t + 2t^2 - t^3 + t^4/5,
    g = (2 - 2t + 2t^2/3)^2 / m4, for t = d/k, u = e/b.
    """
    t, u = d_over_k, e_over_b
    s = 1 - t + t * t / 3
    fx = 0.5 - u + 2 * u * u / 3
    m4 = 1 - 2 * t + 2 * t * t - t**3 + t**4 / 5
    g = (2 - 2 * t + 2 * t * t / 3) ** 2 / m4
    return {
        "a_bz": (1 / math.sqrt(4 * s), "sqrt(n)"),
        "a_kappa": (1 / math.sqrt(fx / 2), "sqrt(N)"),
        "a_phi": (1 / math.sqrt(2 * s * fx), "sqrt(n)"),
        "a_omega": (1 / math.sqrt(4 * m4), f"sqrt(n(1-{g:.4g}n/N))"),
    }
