"""The precision of a strip: first-order propagation, model by model, in linear time.

How (docs/strips.md, "How the std are propagated"):

1. Each model k has the parameters q_k = (by, bz, omega, phi, kappa, X_1, Y_1, Z_1, ...)
   (its relative orientation and model points), functions of the image coordinates of
   photos k and k+1: d q_k = D_k d obs (``roorient.strip.sensitivity``).
2. The chaining function (``roorient.strip.chain``) is a recursion: model k takes the
   state of photo k (its centre C_k and rotation M_k), the strip coordinates of the
   previous model's transfer points and its own q_k, and gives the scale s_k, photo
   k+1 (C_{k+1} = C_k + s_k M_k^T B_k, M_{k+1} = M2_k M_k) and its points
   (P = s_k M_k^T P_m + C_k; a point's strip coordinates are the mean over its models).
   Its derivatives are analytic (``_step``), so every quantity's differential is carried
   forward from the previous model's, not computed by re-running the chain.
3. Every differential is held as its coefficients on independent unit sources
   (the image coordinates of each photo, scaled by a square root of their covariance):
   Cov(a, b) = A B^T.  Photos are independent, so once model k is done the image
   coordinates of photo k enter nothing new; the live state's coefficients on them and
   on everything older are folded into a square root of their covariance (a QR
   factorisation, at most the size of the live state).  Time and memory grow linearly
   with the number of models; the covariance is kept in its block structure (each
   photo's 6 x 6 block and its cross block with the next photo, each point's 3 x 3,
   each scale's variance).  ``full=True`` keeps every coefficient instead and gives the
   whole matrix (on request only: memory grows with the square of the strip).
4. ``track`` (the points of a ground control, ``strip --control``): the covariance of
   every output with those points' coordinates, ``StripCovariance.cross``, still in
   linear time.  Each fold's orthonormal factor Q (old columns = R^T Q^T) is kept.
   A tracked point's row, once final, is carried forward beside the live state, its old
   columns projected by each fold (x Q: what it loses is orthogonal to everything given
   out later), so the outputs of later models meet it in their own columns; for the
   outputs of earlier models a backward sweep takes its row, exact where it became
   final, to each earlier model's columns (x_before = [x_folded Q^T, x_rest]).

Sigma_obs = sigma0^2 diag(sigma_i^2), plus an optional extra covariance of each photo's
image coordinates (``image_cov``: e.g. that of its interior orientation); photos are
taken as independent of each other.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np

from roorient.rotation import angles_from_matrix, rotation_derivatives, rotation_matrix
from roorient.strip.chain import Chained, ModelGeometry, chain, point_index


@dataclass(frozen=True)
class StripCovariance:
    """The propagated covariance of the strip's outputs (``outputs``' order: the K
    scales, then X, Y, Z, omega, phi, kappa of every photo, then X, Y, Z of every point)."""

    scale_var: np.ndarray  # (K,)
    photo: np.ndarray  # (K+1, 6, 6)
    photo_next: np.ndarray  # (K, 6, 6) Cov(photo j, photo j+1)
    point: np.ndarray  # (P, 3, 3)
    theta: np.ndarray  # (K, 5, 5) each model's own by, bz, omega, phi, kappa
    full: np.ndarray | None = None  # the whole matrix, on request
    #: the tracked points (``propagate(track=...)``: indices of ``point_index``'s points)
    tracked: tuple[int, ...] = ()
    #: (n_outputs, 3 T): Cov(every output, X, Y, Z of each tracked point), outputs' order
    cross: np.ndarray | None = None

    def variances(self) -> np.ndarray:
        return np.concatenate([self.scale_var,
                               np.diagonal(self.photo, axis1=1, axis2=2).ravel(),
                               np.diagonal(self.point, axis1=1, axis2=2).ravel()])

    def std(self) -> np.ndarray:
        return np.sqrt(np.clip(self.variances(), 0.0, None))


@dataclass(frozen=True)
class ModelSensitivity:
    """d q_k / d obs of model k: ``jac`` (5 + 3n, 4n) (columns point by point x1, y1,
    x2, y2) and where each column's coordinate sits in its photo's sources: the left
    photo's (x1, y1) at ``left`` (2n,), the right photo's (x2, y2) at ``right`` (2n,)."""

    jac: np.ndarray
    left: np.ndarray
    right: np.ndarray


def outputs(models: tuple[ModelGeometry, ...], q: np.ndarray) -> np.ndarray:
    """F(q): scales, then per photo X, Y, Z, omega, phi, kappa, then the points' X, Y, Z."""
    ch = chain(models, q)
    ang = np.array([angles_from_matrix(m) for m in ch.rotations])
    return np.concatenate([ch.scales, np.column_stack([ch.centres, ang]).ravel(),
                           ch.xyz.ravel()])


def _angle_map(m_new: np.ndarray) -> tuple[np.ndarray, tuple[float, float, float]]:
    """(3, 9): d angles / d vec(M) on the tangent space at M = m_new, and its angles."""
    a = angles_from_matrix(m_new)
    basis = np.column_stack([d.ravel() for d in rotation_derivatives(*a)])  # (9, 3)
    return np.linalg.pinv(basis), a


def _fold(rows: np.ndarray, keep: int, full: bool) -> tuple[np.ndarray, np.ndarray | None]:
    """Fold the first ``keep`` columns (retired sources) into a square root of their
    covariance (QR: rows[:, :keep] = R^T Q^T), unless ``full``; and Q (None: not
    folded)."""
    if full or keep <= rows.shape[0]:
        return rows, None
    qf, r = np.linalg.qr(rows[:, :keep].T)
    return np.hstack([r.T, rows[:, keep:]]), qf


def propagate(models: tuple[ModelGeometry, ...], q: np.ndarray,
              sens: tuple[ModelSensitivity, ...], roots: tuple[np.ndarray, ...],
              full: bool = False, track: tuple[int, ...] = ()) -> StripCovariance:
    """The covariance of ``outputs`` (see the module docstring).

    ``roots[j]``: a square root L_j (n_j, n_j) of the covariance of photo j's sources
    (L L^T = Sigma_j); ``sens[k]`` indexes photo k's (left) and k+1's (right).
    ``track``: points (``point_index``'s indices) whose covariance with every output is
    wanted (``StripCovariance.cross``)."""
    ch = chain(models, q)
    k_models = len(models)
    pts, index, counts = point_index(models)
    last = np.zeros(len(pts), int)
    for k, idx in enumerate(index):
        last[idx] = k
    n_src = [len(r) for r in roots]
    offsets = np.concatenate([[0], np.cumsum(n_src)]).astype(int)
    scale_var = np.zeros(k_models)
    photo = np.zeros((k_models + 1, 6, 6))
    photo_next = np.zeros((k_models, 6, 6))
    point = np.zeros((len(pts), 3, 3))
    theta_cov = np.zeros((k_models, 5, 5))
    rows_f: dict[int, np.ndarray] = {}  # full: output row -> coefficients on all sources
    tracked = {int(g): i for i, g in enumerate(track)}
    trk_ids: list[int] = []  # final tracked points, carried beside the live state
    trk_new: list[np.ndarray] = []  # those final in this model
    given: list[list[tuple[int, np.ndarray]]] = []  # per model: (output row, its rows)
    folds: list[tuple[np.ndarray | None, int]] = []  # per model: Q, columns before
    final_at: list[tuple[list[int], list[np.ndarray]]] = []  # per model: tracked final
    n_out = k_models + 6 * (k_models + 1) + 3 * len(pts)
    cross = np.zeros((n_out, 3 * len(track))) if track else None
    # live state, columns [older (folded) | photo k's sources]
    cols = n_src[0]
    z_c, z_a = np.zeros((3, cols)), np.zeros((3, cols))
    trk = np.zeros((0, cols))
    z_t: dict[str, np.ndarray] = {}  # transfer points of the previous model (strip coords)
    z_acc: dict[int, np.ndarray] = {}  # open points: the sum of their models' coordinates
    start = 0  # model k's slice of q
    for k, (m, sk) in enumerate(zip(models, sens)):
        n_next = n_src[k + 1]
        old = cols - n_src[k]  # the folded columns in front of photo k's
        width = cols + n_next
        pad = ((0, 0), (0, n_next))
        z_c, z_a = np.pad(z_c, pad), np.pad(z_a, pad)
        z_t = {p: np.pad(v, pad) for p, v in z_t.items()}
        z_acc = {p: np.pad(v, pad) for p, v in z_acc.items()}
        dq = np.zeros((len(sk.jac), width))
        dq[:, old + sk.left] = sk.jac[:, _side(0, len(m.points))]
        dq[:, cols + sk.right] = sk.jac[:, _side(1, len(m.points))]
        dq[:, old:cols] = dq[:, old:cols] @ roots[k]
        dq[:, cols:] = dq[:, cols:] @ roots[k + 1]
        d_theta, d_pm = dq[:5], dq[5:].reshape(-1, 3, width)
        theta, pm = q[start:start + 5], q[start + 5:start + m.size].reshape(-1, 3)
        start += m.size
        mk, s = ch.rotations[k], float(ch.scales[k])
        a_k = angles_from_matrix(mk)
        dmk = rotation_derivatives(*a_k)
        rt, drt = mk.T, [d.T for d in dmk]
        b = pm @ mk  # rows R P_m
        ds = np.zeros(width)
        if k > 0:
            ds = _scale_row(models[k - 1], m, ch, k, pm, rt, drt, s, z_t, z_c, z_a, d_pm)
        base = np.array([m.bx, theta[0], theta[1]])
        z_c_new = (z_c + np.outer(rt @ base, ds) + s * sum(np.outer(drt[j] @ base, z_a[j])
                                                          for j in range(3))
                   + s * rt[:, 1:3] @ d_theta[0:2])
        m2 = rotation_matrix(float(theta[2]), float(theta[3]), float(theta[4]))
        dm2 = rotation_derivatives(float(theta[2]), float(theta[3]), float(theta[4]))
        amap, _ = _angle_map(m2 @ mk)
        z_a_new = np.zeros((3, width))
        for j in range(3):
            z_a_new += np.outer(amap @ (m2 @ dmk[j]).ravel(), z_a[j])
            z_a_new += np.outer(amap @ (dm2[j] @ mk).ravel(), d_theta[2 + j])
        # the model's points in the strip: P = s R P_m + C
        z_p = (b[:, :, None] * ds[None, None, :] + z_c[None]
               + s * np.einsum("ab,nbw->naw", rt, d_pm)
               + s * sum((pm @ drt[j].T)[:, :, None] * z_a[j][None, None, :]
                         for j in range(3)))
        scale_var[k] = ds @ ds
        theta_cov[k] = d_theta @ d_theta.T
        prev6, new6 = np.vstack([z_c, z_a]), np.vstack([z_c_new, z_a_new])
        photo[k + 1] = new6 @ new6.T
        photo_next[k] = prev6 @ new6.T
        out_k: list[tuple[int, np.ndarray]] = []
        if tracked and k == 0:
            out_k.append((k_models, prev6))
        if full and k == 0:
            rows_f[k_models] = prev6
        z_t = {}
        following = set(models[k + 1].points) if k + 1 < k_models else set()
        for i, p in enumerate(m.points):
            gi = int(index[k][i])
            acc = z_acc.pop(gi, 0.0) + z_p[i]
            if p in following:
                z_t[p] = z_p[i]
            if last[gi] == k:
                mean = acc / counts[gi]
                point[gi] = mean @ mean.T
                if tracked:
                    out_k.append((k_models + 6 * (k_models + 1) + 3 * gi, mean))
                    if gi in tracked:
                        trk_ids.append(gi)
                        trk_new.append(mean)
                if full:
                    rows_f[k_models + 6 * (k_models + 1) + 3 * gi] = mean
            else:
                z_acc[gi] = acc
        if full:
            rows_f[k] = ds[None]
            rows_f[k_models + 6 * (k + 1)] = new6
        if tracked:
            out_k += [(k, ds[None]), (k_models + 6 * (k + 1), new6)]
            given.append(out_k)
            final_at.append((trk_ids[len(trk_ids) - len(trk_new):], trk_new))
            trk = np.vstack([np.pad(trk, ((0, 0), (0, width - trk.shape[1]))), *trk_new])
            trk_new = []
            assert cross is not None
            c_cols = _columns([tracked[g] for g in trk_ids])
            for row, a in out_k:  # the tracked points final so far, in this model's columns
                cross[row:row + a.shape[0], c_cols] = a @ trk.T
        # fold photo k's sources (no later model sees them) into the older ones
        names_t, names_acc = list(z_t), list(z_acc)
        live = np.vstack([z_c_new, z_a_new] + [z_t[p] for p in names_t]
                         + [z_acc[g] for g in names_acc])
        live, qf = _fold(live, cols, full)
        folds.append((qf, cols))
        cols = live.shape[1]
        z_c, z_a = live[0:3], live[3:6]
        z_t = {p: live[6 + 3 * i:9 + 3 * i] for i, p in enumerate(names_t)}
        o = 6 + 3 * len(names_t)
        z_acc = {g: live[o + 3 * i:o + 3 * i + 3] for i, g in enumerate(names_acc)}
        if qf is not None and tracked:  # the tracked rows' folded columns: projected (x Q)
            keep = folds[-1][1]
            trk = np.hstack([trk[:, :keep] @ qf, trk[:, keep:]])
    if cross is not None:
        _backward(given, folds, final_at, [tracked[g] for g in trk_ids], cross)
    return StripCovariance(scale_var, photo, photo_next, point, theta_cov,
                           _full_matrix(rows_f, int(offsets[-1])) if full else None,
                           tuple(int(g) for g in track), cross)


def _columns(places: list[int]) -> np.ndarray:
    """The columns of ``StripCovariance.cross`` of the tracked points at ``places``."""
    return (3 * np.array(places, int)[:, None] + np.arange(3)).ravel()


def _backward(given: list[list[tuple[int, np.ndarray]]],
              folds: list[tuple[np.ndarray | None, int]],
              final_at: list[tuple[list[int], list[np.ndarray]]], places: list[int],
              cross: np.ndarray) -> None:
    """Cov(the outputs of every model, the tracked points that became final in a later
    one) into ``cross`` (module docstring, 4): their rows, exact where they became final,
    taken back model by model to the columns each model's outputs are in."""
    at: dict[int, int] = {}
    for ids, _ in final_at:
        for g in ids:
            at[g] = len(at)
    t = np.zeros((0, 0))
    mine: list[int] = []  # the tracked points in t, in order
    for k in range(len(given) - 1, -1, -1):
        qf, keep = folds[k]
        if qf is not None and len(mine):  # before the fold: the folded columns times Q^T
            lp = qf.shape[1]
            t = np.hstack([t[:, :lp] @ qf.T, t[:, lp:]])
        if mine:
            c_cols = _columns([places[at[g]] for g in mine])
            for row, a in given[k]:
                cross[row:row + a.shape[0], c_cols] = a @ t[:, :a.shape[1]].T
        ids, rows = final_at[k]
        if ids:
            width = rows[0].shape[1]
            t = np.vstack([np.pad(t, ((0, 0), (0, width - t.shape[1]))) if len(mine)
                           else np.zeros((0, width)), *rows])
            mine += ids
        # model k's columns: model k-1's after its fold (``keep``), then photo k+1's
        if len(mine):
            t = t[:, :keep]


def _side(which: int, n: int) -> np.ndarray:
    """The jacobian columns of the left (0: x1, y1) or right (1: x2, y2) photo."""
    return (4 * np.arange(n)[:, None] + 2 * which + np.arange(2)[None, :]).ravel()


def _scale_row(prev_model: ModelGeometry, m: ModelGeometry, ch: Chained, k: int,
               pm: np.ndarray, rt: np.ndarray, drt: list[np.ndarray], s: float,
               z_t: dict[str, np.ndarray], z_c: np.ndarray, z_a: np.ndarray,
               d_pm: np.ndarray) -> np.ndarray:
    """d s_k: s_k = sum w_i (P_i - C_k).b_i / sum w_i b_i.b_i over the transfer points
    (P_i their strip coordinates in model k-1, b_i = M_k^T P_m,i)."""
    tp = ch.transfer[k]
    here = {p: i for i, p in enumerate(m.points)}
    sel = np.array([here[p] for p in tp], int)
    w = m.weights[sel]
    pm_t = pm[sel]
    b = pm_t @ rt.T
    prev = dict(zip(prev_model.points, ch.per_model[k - 1]))
    a_vec = np.array([prev[p] for p in tp]) - ch.centres[k]
    den = float(np.sum(w * np.sum(b * b, axis=1)))
    ds = -(w @ b) @ z_c / den
    for j in range(3):
        ds = ds + float(np.sum(w * np.sum(a_vec * (pm_t @ drt[j].T), axis=1))) / den * z_a[j]
    for i, p in enumerate(tp):
        ds = ds + (w[i] / den) * (b[i] @ z_t[p])
        g = rt.T @ a_vec[i] - 2.0 * s * pm_t[i]
        ds = ds + (w[i] / den) * (g @ d_pm[sel[i]])
    return ds


def _full_matrix(rows: dict[int, np.ndarray], n_src: int) -> np.ndarray:
    order = sorted(rows)
    t = np.vstack([np.pad(rows[i], ((0, 0), (0, n_src - rows[i].shape[1]))) for i in order])
    cov: np.ndarray = t @ t.T
    return cov


def image_roots(sigma: Mapping[int, np.ndarray], extra: Mapping[int, np.ndarray] | None,
                n_photos: int) -> tuple[np.ndarray, ...]:
    """L_j of every photo's sources: sigma[j] (n_j,) the std of each coordinate, plus an
    extra covariance (n_j, n_j) where ``extra`` has one (Cholesky of the sum)."""
    out = []
    for j in range(n_photos):
        s = np.asarray(sigma[j], float)
        if extra is not None and j in extra:
            out.append(np.linalg.cholesky(np.diag(s**2) + np.asarray(extra[j], float)))
        else:
            out.append(np.diag(s))
    return tuple(out)
