"""The bundle's reduced camera system in its sparse structure (roorient.bundle.factor):
its solves and selected inverse equal the dense ones on blocks of one and of several
groups, with and without the free network's border; the covariance of chosen photos and
points equals the dense inverse's; the photos' ordering is as narrow as scipy's reverse
Cuthill-McKee, and nothing imports scipy."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from _bundle_dense import dense_system

from roorient.bundle import normals as nm
from roorient.bundle.block import build_block
from roorient.bundle.simulate import simulate_block

SAMPLES = Path(__file__).resolve().parents[1] / "samples"


@pytest.mark.parametrize("strips,photos,datum", [
    (2, 4, "control"), (2, 4, "points"), (3, 8, "control"), (3, 8, "points"),
    (3, 8, "photos")])
def test_sparse_solve_and_selected_inverse_equal_the_dense_ones(strips, photos, datum):
    b, st, red, ex, x_dense, q = dense_system(strips, photos, datum)
    k = len(b.photos)
    if strips == 3:
        assert red.s.factor.m >= 3  # several groups: the recursion itself is tested
    dc, dp = nm.solve_step(st, red)
    scale = np.abs(x_dense).max()
    assert np.abs(x_dense[:6 * k] - dc.ravel()).max() < 1e-9 * scale
    assert np.abs(x_dense[6 * k:] - dp.ravel()).max() < 1e-9 * scale
    cof = nm.cofactors(st, red, ex.fixed)
    qs = np.abs(q).max()
    q_cc = q[:6 * k, :6 * k].reshape(k, 6, k, 6).transpose(0, 2, 1, 3)
    assert np.abs(q_cc[np.arange(k), np.arange(k)] - cof.photo_diag).max() < 1e-9 * qs
    pa, pb = st.photo[st.pair_i], st.photo[st.pair_j]
    assert np.abs(q_cc[pa, pb] - cof.photo_pair(pa, pb)).max() < 1e-9 * qs
    assert np.abs(q_cc[pa[0], pb[0]] - cof.photo_pair(pa[0], pb[0])).max() < 1e-9 * qs
    n_p = len(b.points)
    qp = q[6 * k:, 6 * k:].reshape(n_p, 3, n_p, 3)[np.arange(n_p), :, np.arange(n_p)]
    fr = ~ex.fixed  # fixed coordinates: no unknown, cofactor 0
    assert np.abs(qp * fr[:, :, None] * fr[:, None, :] - cof.points).max() < 1e-9 * qs
    c0 = 6 * k + 3 * st.point
    qcp = np.array([q[6 * j:6 * j + 6, c:c + 3] for j, c in zip(st.photo, c0)])
    assert np.abs(qcp * ~ex.fixed[st.point][:, None, :] - cof.obs_cp).max() < 1e-9 * qs


def test_the_covariance_of_chosen_photos_and_points_equals_the_dense_inverse():
    b, st, red, ex, _, q = dense_system(3, 8, "points")
    cof = nm.cofactors(st, red, ex.fixed)
    k = len(b.photos)
    photos = np.array([0, k - 1, 5])  # far apart: outside the selected inverse's pattern
    points = np.array([3, len(b.points) - 1])
    cols = np.concatenate([np.arange(6 * j, 6 * j + 6) for j in photos]
                          + [np.arange(6 * k + 3 * p, 6 * k + 3 * p + 3) for p in points])
    want = q[np.ix_(cols, cols)]
    got = cof.covariance(photos, points)
    assert got.shape == (24, 24)
    assert np.abs(got - want).max() < 1e-9 * np.abs(q).max()
    with pytest.raises(ValueError):
        cof.photo_pair(0, k - 1)  # the first and last photos share no point


def test_neither_adjust_nor_the_bundle_imports_scipy():
    """The library is numpy only: the bundle orders its photos itself."""
    code = (
        "import sys\n"
        "from roorient.cli.main import main\n"
        "from roorient.bundle import run_bundle\n"
        "from roorient.bundle.simulate import simulate_block\n"
        "sb = simulate_block(2, 4)\n"
        "run_bundle(sb.obs, sb.c, control=sb.control)\n"
        "try:\n"
        f"    main(['adjust', {str(SAMPLES / 'strip.csv')!r}, '--format', 'jsonl'])\n"
        "except SystemExit as e:\n"
        "    assert e.code == 0, e.code\n"
        "bad = sorted(k for k in sys.modules if k.split('.')[0] == 'scipy')\n"
        "print(bad[:5], file=sys.stderr)\n"
        "sys.exit(1 if bad else 0)\n"
    )
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert proc.returncode == 0, proc.stderr


@pytest.mark.parametrize("strips,photos", [(3, 8), (5, 12), (4, 40)])
def test_the_ordering_is_as_narrow_as_scipys_reverse_cuthill_mckee(strips, photos):
    sparse = pytest.importorskip("scipy.sparse")
    csgraph = pytest.importorskip("scipy.sparse.csgraph")
    from roorient.bundle.factor import order

    sb = simulate_block(strips, photos, spacing=400.0)
    b = build_block(sb.obs, sb.c, sb.control)
    st = nm.structure(b.photo, b.point, len(b.photos), len(b.points))
    pa, pb, _, _ = st.photo_pairs
    k = len(b.photos)
    pos = order(k, pa, pb)
    assert sorted(pos.tolist()) == list(range(k))
    g = sparse.csr_matrix((np.ones(len(pa)), (pa, pb)), shape=(k, k))
    perm = csgraph.reverse_cuthill_mckee(g, symmetric_mode=True)
    ref = np.empty(k, int)
    ref[perm] = np.arange(k)
    width = int(np.abs(pos[pa] - pos[pb]).max())
    assert width <= int(np.abs(ref[pa] - ref[pb]).max())
    if strips == 4:  # long strips: across them, far narrower than strip by strip
        assert width < int(np.abs(pa - pb).max()) / 2


def test_datum_over_the_photos_is_the_minimum_trace_of_the_centres():
    """At the same linearisation, the centres' covariance over the photos' datum is the
    point datum's projected orthogonally off the similarities of the centres (Baarda's
    S-transformation to the minimum trace): equal, and of a smaller trace."""
    b, st, red_p, ex_p, _, _ = dense_system(3, 8, "points")
    _, _, red_c, ex_c, _, _ = dense_system(3, 8, "photos")
    k = len(b.photos)
    q_p = nm.cofactors(st, red_p, ex_p.fixed).covariance(np.arange(k), np.array([], int))
    q_c = nm.cofactors(st, red_c, ex_c.fixed).covariance(np.arange(k), np.array([], int))
    cen = np.concatenate([np.arange(6 * j, 6 * j + 3) for j in range(k)])
    h = ex_c.photo_datum[:, :3].reshape(3 * k, 7)  # the similarities on the centres
    proj = np.eye(3 * k) - h @ np.linalg.solve(h.T @ h, h.T)
    want = proj @ q_p[np.ix_(cen, cen)] @ proj
    assert np.abs(q_c[np.ix_(cen, cen)] - want).max() < 1e-9 * np.abs(want).max()
    assert np.trace(q_c[np.ix_(cen, cen)]) < np.trace(q_p[np.ix_(cen, cen)])


def test_the_cli_datum_and_covariance_options(tmp_path):
    import json

    obs = str(SAMPLES / "bundle" / "obs.csv")
    recs = {}
    for datum in ("points", "photos"):
        out = tmp_path / f"{datum}.json"
        proc = subprocess.run(
            [sys.executable, "-m", "roorient", "bundle", obs, "--sigma-image", "0.005",
             "--sigma0", "1", "--datum", datum, "--covariance", "101,P0076,204",
             "--format", "json", "-o", str(out)], capture_output=True, text=True)
        assert proc.returncode == 0, proc.stderr
        recs[datum] = json.loads(out.read_text(encoding="utf-8"))
    pts, pho = recs["points"], recs["photos"]
    assert pts["datum"]["over"] == "points" and pho["datum"]["over"] == "photos"
    assert "minimum trace of the points' covariance" in pts["datum"]["text"]
    assert "minimum trace of the projection centres' covariance" in pho["datum"]["text"]
    # the same shape: residuals, redundancy numbers and m0 do not depend on the datum
    for key in ("vx", "vy", "rx", "ry"):
        a = np.array([o[key] for o in pts["observations"]])
        c = np.array([o[key] for o in pho["observations"]])
        assert np.abs(a - c).max() < 1e-9 * np.abs(a).max()
    assert pho["statistics"]["m0"] == pytest.approx(pts["statistics"]["m0"], rel=1e-9)

    def centre_trace(rec):
        return sum(p[s] ** 2 for p in rec["photos"] for s in ("sX", "sY", "sZ"))

    assert centre_trace(pho) < centre_trace(pts)
    cov = pho["covariance"]
    assert [u.get("photo", u.get("point")) for u in cov["unknowns"]] == (
        ["101"] * 6 + ["204"] * 6 + ["P0076"] * 3)
    m = np.array(cov["matrix"])
    assert np.allclose(m, m.T, rtol=0, atol=1e-12 * np.abs(m).max())
    ph = {p["photo"]: p for p in pho["photos"]}
    pt = {p["point"]: p for p in pho["points"]}
    std = np.sqrt(np.diag(m))
    want = ([ph["101"][s] for s in ("sX", "sY", "sZ", "somega", "sphi", "skappa")]
            + [ph["204"][s] for s in ("sX", "sY", "sZ", "somega", "sphi", "skappa")]
            + [pt["P0076"][s] for s in ("sX", "sY", "sZ")])
    assert np.allclose(std, want, rtol=1e-9, atol=0)
    bad = subprocess.run([sys.executable, "-m", "roorient", "bundle", obs, "--covariance",
                          "nope"], capture_output=True, text=True)
    assert bad.returncode == 2 and "nope is not a photo or a point" in bad.stderr
    assert len(bad.stderr.strip().splitlines()) == 1


def _prim_by_scanning(b):
    """The spanning tree by the O(K^2) scan the heap replaced: every step looks at every
    (placed, new) pair for the most placed points in common, then the most shared; ties
    to the earliest placed photo, then the first new one."""
    from roorient.bundle.approximations import MIN_PAIR, MIN_TRANSFER

    k = len(b.photos)
    sets = [set(b.point[b.photo == j].tolist()) for j in range(k)]
    shared = np.array([[len(sets[a] & sets[c]) if a != c else 0 for c in range(k)]
                       for a in range(k)])
    placed = [int(np.argmax(shared.sum(axis=1)))]
    known: set[int] = set()
    tree = []
    while len(placed) < k:
        best = None
        for a in placed:
            for c in np.flatnonzero(shared[a] >= MIN_PAIR).tolist():
                if c in placed:
                    continue
                n_t = len(sets[a] & sets[c] & known)
                key = (n_t if known else 0, int(shared[a, c]))
                if (known and n_t < MIN_TRANSFER) or (best is not None and key <= best[0]):
                    continue
                best = (key, a, c)
        _, a, c = best
        known |= sets[a] & sets[c]
        placed.append(c)
        tree.append((a, c))
    return tuple(tree)


@pytest.mark.parametrize("strips,photos", [(3, 8), (4, 6)])
def test_the_approximations_tree_from_the_heap_is_prims(strips, photos):
    from roorient.bundle.approximations import approximate

    sb = simulate_block(strips, photos)
    b = build_block(sb.obs, sb.c, sb.control)
    assert approximate(b).tree == _prim_by_scanning(b)
