"""The distributions the adjustment statistics need, with numpy and math only.

- normal: ``norm_cdf``, ``norm_sf``, ``norm_ppf``
- chi-square: ``chi2_cdf``, ``chi2_sf``, ``chi2_ppf`` via the regularised
  incomplete gamma function P(a, x) / Q(a, x)
- Student t: ``t_cdf``, ``t_sf``, ``t_ppf`` via the regularised incomplete
  beta function I_x(a, b)
- Pope's tau: ``tau_cdf``, ``tau_ppf``.  A tau_f variable (f = redundancy) is
  tau = t * sqrt(f) / sqrt(f - 1 + t^2) with t ~ t_{f-1}; it is bounded,
  |tau| < sqrt(f).  For f = 1 it is degenerate (|tau| = 1) and has no ppf.

The cdf/sf functions take arrays (they are used for whole stacks of models);
the ppf functions take scalars and are cached (critical values depend only on
the probability and the degrees of freedom).  The special functions follow the
classic series / continued-fraction split (Numerical Recipes, 6.2 and 6.4,
modified Lentz), iterated on whole arrays until every element has converged.
Accuracy is ~1e-13 relative; tests compare against scipy.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from functools import lru_cache

import numpy as np

_EPS = 1e-15  # convergence: relative size of the last term (a few ulp)
_TINY = 1e-300
_MAXIT = 2000

_lgamma = np.vectorize(math.lgamma, otypes=[float])
_erfc = np.vectorize(math.erfc, otypes=[float])


def _asfloat(a: np.ndarray) -> float | np.ndarray:
    return float(a) if a.ndim == 0 else a


# --- scalar versions for the quantile searches (pure math, no array overhead) ---


def _gammainc_scalar(a: float, x: float) -> tuple[float, float]:
    """P(a, x), Q(a, x) for scalars (same series / continued fraction as above)."""
    if x <= 0.0:
        return 0.0, 1.0
    if math.isinf(x):
        return 1.0, 0.0
    front = math.exp(-x + a * math.log(x) - math.lgamma(a))
    if x < a + 1.0:
        ap, term = a, 1.0 / a
        total = term
        for _ in range(_MAXIT):
            ap += 1.0
            term *= x / ap
            total += term
            if abs(term) < abs(total) * _EPS:
                break
        p = total * front
        return p, 1.0 - p
    b = x + 1.0 - a
    c = 1.0 / _TINY
    d = 1.0 / b
    h = d
    for i in range(1, _MAXIT):
        an = -i * (i - a)
        b += 2.0
        d = an * d + b
        d = _TINY if abs(d) < _TINY else d
        c = b + an / c
        c = _TINY if abs(c) < _TINY else c
        d = 1.0 / d
        delta = d * c
        h *= delta
        if abs(delta - 1.0) < _EPS:
            break
    q = front * h
    return 1.0 - q, q


def _betacf_scalar(a: float, b: float, x: float) -> float:
    qab, qap, qam = a + b, a + 1.0, a - 1.0
    c = 1.0
    d = 1.0 - qab * x / qap
    d = 1.0 / (_TINY if abs(d) < _TINY else d)
    h = d
    for m in range(1, _MAXIT):
        m2 = 2 * m
        for aa in (m * (b - m) * x / ((qam + m2) * (a + m2)),
                   -(a + m) * (qab + m) * x / ((a + m2) * (qap + m2))):
            d = 1.0 + aa * d
            d = 1.0 / (_TINY if abs(d) < _TINY else d)
            c = 1.0 + aa / c
            c = _TINY if abs(c) < _TINY else c
            delta = d * c
            h *= delta
        if abs(delta - 1.0) < _EPS:
            break
    return h


def _betainc_scalar(a: float, b: float, x: float) -> float:
    if x <= 0.0:
        return 0.0
    if x >= 1.0:
        return 1.0
    front = math.exp(math.lgamma(a + b) - math.lgamma(a) - math.lgamma(b)
                     + a * math.log(x) + b * math.log1p(-x))
    if x < (a + 1.0) / (a + b + 2.0):
        return front * _betacf_scalar(a, b, x) / a
    return 1.0 - front * _betacf_scalar(b, a, 1.0 - x) / b


# --- normal -----------------------------------------------------------------


def norm_cdf(x: np.ndarray | float) -> float | np.ndarray:
    """Standard normal distribution function Phi(x)."""
    return _asfloat(0.5 * _erfc(-np.asarray(x, float) / math.sqrt(2.0)))


def norm_sf(x: np.ndarray | float) -> float | np.ndarray:
    """1 - Phi(x), accurate in the upper tail."""
    return _asfloat(0.5 * _erfc(np.asarray(x, float) / math.sqrt(2.0)))


def norm_ppf(q: float) -> float:
    """Inverse of Phi: Acklam's rational approximation refined by two Halley steps."""
    q = float(q)
    if not 0.0 < q < 1.0:
        if q == 0.0:
            return -math.inf
        if q == 1.0:
            return math.inf
        raise ValueError(f"probability {q}; expected 0 <= q <= 1")
    a = (-3.969683028665376e01, 2.209460984245205e02, -2.759285104469687e02,
         1.383577518672690e02, -3.066479806614716e01, 2.506628277459239e00)
    b = (-5.447609879822406e01, 1.615858368580409e02, -1.556989798598866e02,
         6.680131188771972e01, -1.328068155288572e01)
    c = (-7.784894002430293e-03, -3.223964580411365e-01, -2.400758277161838e00,
         -2.549732539343734e00, 4.374664141464968e00, 2.938163982698783e00)
    d = (7.784695709041462e-03, 3.224671290700398e-01, 2.445134137142996e00,
         3.754408661907416e00)
    lo = 0.02425
    if q < lo:
        s = math.sqrt(-2 * math.log(q))
        x = (((((c[0] * s + c[1]) * s + c[2]) * s + c[3]) * s + c[4]) * s + c[5]) / \
            ((((d[0] * s + d[1]) * s + d[2]) * s + d[3]) * s + 1)
    elif q <= 1 - lo:
        s = q - 0.5
        r = s * s
        x = (((((a[0] * r + a[1]) * r + a[2]) * r + a[3]) * r + a[4]) * r + a[5]) * s / \
            (((((b[0] * r + b[1]) * r + b[2]) * r + b[3]) * r + b[4]) * r + 1)
    else:
        s = math.sqrt(-2 * math.log1p(-q))
        x = -(((((c[0] * s + c[1]) * s + c[2]) * s + c[3]) * s + c[4]) * s + c[5]) / \
            ((((d[0] * s + d[1]) * s + d[2]) * s + d[3]) * s + 1)
    for _ in range(2):
        # Halley on the tail that is computed without cancellation
        if x < 0:
            e = 0.5 * math.erfc(-x / math.sqrt(2)) - q
        else:
            e = (1 - q) - 0.5 * math.erfc(x / math.sqrt(2))
        u = e * math.sqrt(2 * math.pi) * math.exp(x * x / 2)
        x = x - u / (1 + x * u / 2)
    return x


# --- incomplete gamma / chi-square ------------------------------------------


def gammainc_pq(a: np.ndarray | float, x: np.ndarray | float) -> tuple[np.ndarray, np.ndarray]:
    """Regularised incomplete gamma P(a, x) and its complement Q(a, x) (a > 0, x >= 0)."""
    a, x = np.broadcast_arrays(np.asarray(a, float), np.asarray(x, float))
    shape = x.shape
    a = a.astype(float).ravel()
    x = x.astype(float).ravel()
    p = np.full(a.shape, np.nan)
    q = np.full(a.shape, np.nan)
    ok = (a > 0) & (x >= 0) & np.isfinite(a)
    zero = ok & (x == 0)
    p[zero], q[zero] = 0.0, 1.0
    inf = ok & np.isinf(x)
    p[inf], q[inf] = 1.0, 0.0
    work = ok & (x > 0) & np.isfinite(x)
    ser = work & (x < a + 1)
    cf = work & ~ser
    if ser.any():
        aa, xx = a[ser], x[ser]
        ap = aa.copy()
        term = 1.0 / aa
        total = term.copy()
        for _ in range(_MAXIT):
            ap += 1.0
            term *= xx / ap
            total += term
            if np.all(np.abs(term) < np.abs(total) * _EPS):
                break
        pp = total * np.exp(-xx + aa * np.log(xx) - _lgamma(aa))
        p[ser] = pp
        q[ser] = 1.0 - pp
    if cf.any():
        aa, xx = a[cf], x[cf]
        bb = xx + 1.0 - aa
        cc = np.full(aa.shape, 1.0 / _TINY)
        dd = 1.0 / bb
        h = dd.copy()
        for i in range(1, _MAXIT):
            an = -i * (i - aa)
            bb = bb + 2.0
            dd = an * dd + bb
            dd = np.where(np.abs(dd) < _TINY, _TINY, dd)
            cc = bb + an / cc
            cc = np.where(np.abs(cc) < _TINY, _TINY, cc)
            dd = 1.0 / dd
            delta = dd * cc
            h *= delta
            if np.all(np.abs(delta - 1.0) < _EPS):
                break
        qq = np.exp(-xx + aa * np.log(xx) - _lgamma(aa)) * h
        q[cf] = qq
        p[cf] = 1.0 - qq
    return p.reshape(shape), q.reshape(shape)


def chi2_cdf(x: np.ndarray | float, f: np.ndarray | float) -> float | np.ndarray:
    """P(X <= x) for X ~ chi^2(f)."""
    xa = np.maximum(np.asarray(x, float), 0.0)
    return _asfloat(gammainc_pq(np.asarray(f, float) / 2.0, xa / 2.0)[0])


def chi2_sf(x: np.ndarray | float, f: np.ndarray | float) -> float | np.ndarray:
    """P(X > x) for X ~ chi^2(f), accurate in the upper tail."""
    xa = np.maximum(np.asarray(x, float), 0.0)
    return _asfloat(gammainc_pq(np.asarray(f, float) / 2.0, xa / 2.0)[1])


def _bisect(func: Callable[[float], float], lo: float, hi: float, iters: int = 200) -> float:
    """Root of an increasing ``func`` in [lo, hi] (func(lo) < 0 < func(hi))."""
    for _ in range(iters):
        mid = 0.5 * (lo + hi)
        if mid in (lo, hi):
            break
        if func(mid) < 0:
            lo = mid
        else:
            hi = mid
    return 0.5 * (lo + hi)


@lru_cache(maxsize=1024)
def chi2_ppf(q: float, f: float) -> float:
    """The q-quantile of chi^2(f)."""
    if not 0.0 < q < 1.0:
        raise ValueError(f"probability {q}; expected 0 < q < 1")
    if not f > 0:
        raise ValueError(f"degrees of freedom {f}; expected > 0")
    a = f / 2.0
    hi = max(1.0, 2.0 * f)
    while _gammainc_scalar(a, hi / 2.0)[0] < q:
        hi *= 2.0
    if q < 0.5:
        return _bisect(lambda t: _gammainc_scalar(a, t / 2.0)[0] - q, 0.0, hi)
    return _bisect(lambda t: (1.0 - q) - _gammainc_scalar(a, t / 2.0)[1], 0.0, hi)


# --- incomplete beta / Student t / tau ----------------------------------------


def _betacf(a: np.ndarray, b: np.ndarray, x: np.ndarray) -> np.ndarray:
    qab = a + b
    qap = a + 1.0
    qam = a - 1.0
    c = np.ones_like(x)
    d = 1.0 - qab * x / qap
    d = np.where(np.abs(d) < _TINY, _TINY, d)
    d = 1.0 / d
    h = d.copy()
    for m in range(1, _MAXIT):
        m2 = 2 * m
        aa = m * (b - m) * x / ((qam + m2) * (a + m2))
        d = 1.0 + aa * d
        d = np.where(np.abs(d) < _TINY, _TINY, d)
        c = 1.0 + aa / c
        c = np.where(np.abs(c) < _TINY, _TINY, c)
        d = 1.0 / d
        h *= d * c
        aa = -(a + m) * (qab + m) * x / ((a + m2) * (qap + m2))
        d = 1.0 + aa * d
        d = np.where(np.abs(d) < _TINY, _TINY, d)
        c = 1.0 + aa / c
        c = np.where(np.abs(c) < _TINY, _TINY, c)
        d = 1.0 / d
        delta = d * c
        h *= delta
        if np.all(np.abs(delta - 1.0) < _EPS):
            break
    return h


def betainc(a: np.ndarray | float, b: np.ndarray | float, x: np.ndarray | float) -> np.ndarray:
    """Regularised incomplete beta I_x(a, b) for a, b > 0 and 0 <= x <= 1."""
    a, b, x = (np.asarray(v, float) for v in np.broadcast_arrays(
        np.asarray(a, float), np.asarray(b, float), np.asarray(x, float)))
    shape = x.shape
    a, b, x = a.ravel(), b.ravel(), x.ravel()
    out = np.full(x.shape, np.nan)
    ok = (a > 0) & (b > 0) & (x >= 0) & (x <= 1)
    out[ok & (x == 0)] = 0.0
    out[ok & (x == 1)] = 1.0
    work = ok & (x > 0) & (x < 1)
    if work.any():
        aa, bb, xx = a[work], b[work], x[work]
        front = np.exp(_lgamma(aa + bb) - _lgamma(aa) - _lgamma(bb)
                       + aa * np.log(xx) + bb * np.log1p(-xx))
        direct = xx < (aa + 1.0) / (aa + bb + 2.0)
        res = np.empty(xx.shape)
        if direct.any():
            res[direct] = front[direct] * _betacf(aa[direct], bb[direct], xx[direct]) / aa[direct]
        sw = ~direct
        if sw.any():
            res[sw] = 1.0 - front[sw] * _betacf(bb[sw], aa[sw], 1.0 - xx[sw]) / bb[sw]
        out[work] = res
    return out.reshape(shape)


def t_sf(t: np.ndarray | float, nu: np.ndarray | float) -> float | np.ndarray:
    """P(T > t) for Student's t with nu degrees of freedom."""
    t = np.asarray(t, float)
    nu = np.asarray(nu, float)
    tail = 0.5 * betainc(nu / 2.0, 0.5, nu / (nu + t * t))  # P(T > |t|)
    return _asfloat(np.where(t >= 0, tail, 1.0 - tail))


def t_cdf(t: np.ndarray | float, nu: np.ndarray | float) -> float | np.ndarray:
    """P(T <= t) for Student's t with nu degrees of freedom."""
    return _asfloat(1.0 - np.asarray(t_sf(t, nu)))


@lru_cache(maxsize=1024)
def t_ppf(q: float, nu: float) -> float:
    """The q-quantile of Student's t with nu degrees of freedom."""
    if not 0.0 < q < 1.0:
        raise ValueError(f"probability {q}; expected 0 < q < 1")
    if not nu > 0:
        raise ValueError(f"degrees of freedom {nu}; expected > 0")
    if q == 0.5:
        return 0.0
    if q < 0.5:
        return -t_ppf(1.0 - q, nu)
    # P(T > t) = 0.5 I_{nu/(nu+t^2)}(nu/2, 1/2) = 1 - q: solve for x = nu/(nu+t^2)
    target = 2.0 * (1.0 - q)
    xr = _bisect(lambda x: _betainc_scalar(nu / 2.0, 0.5, x) - target, 0.0, 1.0, iters=1100)
    return math.sqrt(nu * (1.0 - xr) / xr)


def tau_from_t(t: np.ndarray | float, f: np.ndarray | float) -> np.ndarray:
    """tau_f = t sqrt(f) / sqrt(f - 1 + t^2), t ~ t_{f-1}."""
    t = np.asarray(t, float)
    f = np.asarray(f, float)
    return np.asarray(t * np.sqrt(f) / np.sqrt(f - 1.0 + t * t))


def t_from_tau(tau: np.ndarray | float, f: np.ndarray | float) -> np.ndarray:
    """Inverse of ``tau_from_t``: t = tau sqrt(f - 1) / sqrt(f - tau^2)."""
    tau = np.asarray(tau, float)
    f = np.asarray(f, float)
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.asarray(tau * np.sqrt(f - 1.0) / np.sqrt(f - tau * tau))


def tau_cdf(x: np.ndarray | float, f: np.ndarray | float) -> float | np.ndarray:
    """P(tau <= x) for Pope's tau with f >= 2 degrees of freedom."""
    x = np.asarray(x, float)
    f = np.asarray(f, float)
    lim = np.sqrt(f)
    inside = np.clip(x, -lim, lim)
    t = t_from_tau(inside, f)
    c = np.asarray(t_cdf(np.where(np.isfinite(t), t, 0.0), f - 1.0))
    c = np.where(x >= lim, 1.0, np.where(x <= -lim, 0.0, c))
    return _asfloat(c)


@lru_cache(maxsize=1024)
def tau_ppf(q: float, f: float) -> float:
    """The q-quantile of Pope's tau with f >= 2 degrees of freedom."""
    if not f >= 2:
        raise ValueError(f"degrees of freedom {f}; tau needs f >= 2 (f = 1 is degenerate)")
    return float(tau_from_t(t_ppf(q, f - 1.0), f))
