"""roorient's bundle against COLMAP's bundle adjuster (pycolmap, Ceres) on the same block
with the control held fixed (issue 23's peer comparison).

    pip install pycolmap      # 4.2.1 here; a benchmark-only dependency
    OPENBLAS_NUM_THREADS=1 python benchmarks/bundle_colmap.py

The issue's 3 x 8 block (roorient.bundle.simulate), 5 µm noise, perimeter control held
fixed.  roorient runs the whole pipeline (automatic approximations, adjustment, every
statistic); pycolmap starts twice from roorient's solution perturbed (1 mrad, 1 m) and
solves with the same fixed points (constant 3D points), the intrinsics constant and its
default (trivial) loss.  Conventions: COLMAP's camera looks along +z with y down, so
R_colmap = D M, t = -D M C with D = diag(1, -1, -1), and (u, v) = (x, -y) with f = c and
the principal point at 0 (millimetres as "pixels").
"""

from __future__ import annotations

import sys
import time
from dataclasses import replace

import numpy as np
import pycolmap

from roorient.bundle import run_bundle
from roorient.bundle.simulate import simulate_block
from roorient.rotation import angles_from_matrix, rotation_matrix

D = np.diag([1.0, -1.0, -1.0])


def build(b, c, angles, centres, xyz):  # noqa: ANN001, ANN201
    """A pycolmap reconstruction of block ``b`` at the given exterior orientations."""
    rec = pycolmap.Reconstruction()
    cam = pycolmap.Camera(model="SIMPLE_PINHOLE", width=230, height=230,
                          params=[c, 0.0, 0.0], camera_id=1)
    rec.add_camera_with_trivial_rig(cam)
    rows: dict[int, list[tuple[int, int]]] = {j: [] for j in range(len(b.photos))}
    for i, (j, k) in enumerate(zip(b.photo, b.point)):
        rows[int(j)].append((i, int(k)))
    tracks: dict[int, list[tuple[int, int]]] = {}
    for j in range(len(b.photos)):
        pts = [pycolmap.Point2D(np.array([b.xy[i, 0], -b.xy[i, 1]])) for i, _ in rows[j]]
        im = pycolmap.Image(name=b.photos[j], points2D=pycolmap.Point2DList(pts),
                            camera_id=1, image_id=j + 1)
        m = D @ rotation_matrix(*angles[j])
        rec.add_image_with_trivial_frame(
            im, pycolmap.Rigid3d(pycolmap.Rotation3d(m), -m @ centres[j]))
        for e, (_, k) in enumerate(rows[j]):
            tracks.setdefault(k, []).append((j + 1, e))
    pid = {}
    for k in range(len(b.points)):
        tr = pycolmap.Track()
        for im_id, e in tracks[k]:
            tr.add_element(im_id, e)
        pid[k] = rec.add_point3D(xyz[k], tr)
    return rec, pid


def colmap_solve(b, c, angles, centres, xyz):  # noqa: ANN001, ANN201
    rec, pid = build(b, c, angles, centres, xyz)
    cfg = pycolmap.BundleAdjustmentConfig()
    for j in range(len(b.photos)):
        cfg.add_image(j + 1)
    cfg.set_constant_cam_intrinsics(1)
    for k in np.flatnonzero(b.fixed.all(axis=1)):
        cfg.add_constant_point(pid[k])
    opt = pycolmap.BundleAdjustmentOptions()
    opt.refine_focal_length = opt.refine_principal_point = opt.refine_extra_params = False
    opt.print_summary = False
    so = opt.ceres.solver_options
    so.function_tolerance = so.gradient_tolerance = so.parameter_tolerance = 1e-16
    so.max_num_iterations = 200
    t = time.perf_counter()
    pycolmap.create_default_bundle_adjuster(opt, cfg, rec).solve()
    dt = time.perf_counter() - t
    n = len(b.photos)
    cen = np.array([rec.image(j + 1).cam_from_world().inverse().translation for j in range(n)])
    ang = np.array([angles_from_matrix(D @ rec.image(j + 1).cam_from_world().rotation.matrix())
                    for j in range(n)])
    pts = np.array([rec.point3D(pid[k]).xyz for k in range(len(b.points))])
    return cen, ang, pts, dt


def main() -> int:
    sb = simulate_block(3, 8)
    rng = np.random.default_rng(1)
    obs = replace(sb.obs, x=sb.obs.x + rng.normal(0, 0.005, len(sb.obs.x)),
                  y=sb.obs.y + rng.normal(0, 0.005, len(sb.obs.y)))
    t = time.perf_counter()
    res = run_bundle(obs, sb.c, control=sb.control, sigma_image=0.005, sigma0=1.0)
    t_ro = time.perf_counter() - t
    sol = res.solution
    b = sol.block
    fixed = b.fixed.all(axis=1)
    runs = []
    for seed in (2, 3):  # two COLMAP runs from different starts
        r = np.random.default_rng(seed)
        ang0 = sol.angles + r.normal(0, 1e-3, sol.angles.shape)
        cen0 = sol.centres + r.normal(0, 1.0, sol.centres.shape)
        xyz0 = sol.xyz + r.normal(0, 1.0, sol.xyz.shape)
        xyz0[fixed] = b.known[fixed]
        runs.append(colmap_solve(b, sb.c, ang0, cen0, xyz0))
    for i, (cen, ang, pts, dt) in enumerate(runs):
        print(f"pycolmap run {i + 1} ({dt:.3f} s for the solve) against roorient: max |dC| "
              f"{np.abs(cen - sol.centres).max():.2e} m, max |d angle| "
              f"{np.abs(ang - sol.angles).max():.2e} rad, max |dP| "
              f"{np.abs(pts - sol.xyz).max():.2e} m")
    print(f"the two pycolmap runs: max |dC| {np.abs(runs[0][0] - runs[1][0]).max():.2e} m, "
          f"max |dP| {np.abs(runs[0][2] - runs[1][2]).max():.2e} m")
    print(f"roorient's std: median sX, sY, sZ of the photos "
          f"{np.median(sol.photo_std()[:, :3]):.3f} m")
    print(f"roorient's whole run {t_ro:.2f} s (approximations, adjustment, every statistic) "
          f"= {t_ro / runs[0][3]:.1f} x pycolmap's solve")
    return 0


if __name__ == "__main__":
    sys.exit(main())
