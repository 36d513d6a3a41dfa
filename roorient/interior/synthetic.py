"""Synthetic raw measurements with known truth, for tests and the samples.

A known camera (fiducials, principal point, distortion, refraction) and a known stereo
pair become what a scanner gives: pixel coordinates of the fiducial marks and of the
points of each photo.  The inverse of each step of the raw chain:

* refined coordinates (reduced to the principal point) from ``project_pair``;
* the fiducial-system coordinates whose refinement gives them (``unrefine``: the fixed
  point x_f = xp + x' − Σ Δx(x_f), iterated to machine precision);
* pixels from the fiducial system by the inverse of each photo's affine transform
  (u = column, v = row counted downwards, so the transform is mirrored).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from roorient.interior.refine import CORRECTIONS, refine
from roorient.io.camera import Camera
from roorient.relative.iterate import project_pair

#: a mapping camera: 8 fiducials (corners and sides), mm
FIDUCIALS = {"1": (-110.0, 0.0), "2": (110.0, 0.0), "3": (0.0, 110.0), "4": (0.0, -110.0),
             "5": (-106.0, -106.0), "6": (106.0, 106.0), "7": (-106.0, 106.0),
             "8": (106.0, -106.0)}


def camera(**changes: object) -> Camera:
    """The synthetic camera: c = 152.1 mm, distortion of a few micrometres."""
    kw: dict[str, object] = dict(
        focal=152.1, principal_point=(0.012, -0.008), fiducials=dict(FIDUCIALS),
        radial_k=(-4e-5, 6e-9, -2e-13, 0.0), decentering=(2e-7, -1.5e-7),
        refraction=(3000.0, 400.0), name="synthetic")
    kw.update(changes)
    return Camera(**kw)  # type: ignore[arg-type]


def unrefine(cam: Camera, x: np.ndarray, y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Fiducial-system coordinates (mm) whose refinement is (x, y)."""
    xf = x + cam.principal_point[0]
    yf = y + cam.principal_point[1]
    for _ in range(50):
        r = refine(cam, xf, yf)
        dx = sum(r.corrections[n][0] for n in CORRECTIONS)
        dy = sum(r.corrections[n][1] for n in CORRECTIONS)
        nx = x + cam.principal_point[0] - dx
        ny = y + cam.principal_point[1] - dy
        done = np.max(np.abs(nx - xf)) + np.max(np.abs(ny - yf)) < 1e-15
        xf, yf = nx, ny
        if done:
            break
    return np.asarray(xf), np.asarray(yf)


def to_pixels(params: np.ndarray, x: np.ndarray, y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(u, v) whose affine image x = a u + b v + tx, y = c u + d v + ty is (x, y)."""
    a, b, c, d, tx, ty = params
    j = np.array([[a, b], [c, d]])
    uv = np.linalg.solve(j, np.vstack([x - tx, y - ty]))
    return uv[0], uv[1]


def scan_affine(pixel: float, rotation: float, shear: float, size: float) -> np.ndarray:
    """An affine from pixels (u right, v down) to the fiducial system with the origin at
    the centre of a ``size``-pixel square scan."""
    s, r, e = pixel, rotation, shear
    j = s * np.array([[np.cos(r), np.sin(r + e)], [np.sin(r), -np.cos(r + e)]])
    t = -j @ np.array([size / 2, size / 2])
    return np.array([j[0, 0], j[0, 1], j[1, 0], j[1, 1], t[0], t[1]])


@dataclass(frozen=True)
class RawPair:
    """The raw measurements of a synthetic pair, and the truth."""

    camera: Camera
    points: tuple[str, ...]
    truth: np.ndarray  # (by, bz, omega, phi, kappa), Kraus system
    bx: float
    affine: dict[str, np.ndarray]  # photo -> pixel-to-fiducial affine
    marks: dict[str, tuple[np.ndarray, np.ndarray]]  # photo -> (u, v) of FIDUCIALS order
    pixels: dict[str, tuple[np.ndarray, np.ndarray]]  # photo -> (u, v) of the points
    refined: dict[str, tuple[np.ndarray, np.ndarray]]  # photo -> true refined (x, y)


def raw_pair(seed: int = 1, n: int = 12, noise_px: float = 0.0, bx: float = 90.0,
             truth: tuple[float, ...] = (1.2, -0.8, 0.012, -0.009, 0.02)) -> RawPair:
    """Pixel measurements of the fiducials and of n points in the two photos L and R."""
    rng = np.random.default_rng(seed)
    cam = camera()
    c = cam.focal
    X = rng.uniform(-0.1 * bx, 1.1 * bx, n)
    Y = rng.uniform(-90.0, 90.0, n)
    Z = -c * (1 + rng.uniform(-0.1, 0.1, n))
    t = np.asarray(truth, float)
    x1, y1, x2, y2 = project_pair(X, Y, Z, focal=c, bx=bx, totals=t)
    aff = {"L": scan_affine(0.021, 0.004, 0.0003, 11000.0),
           "R": scan_affine(0.0211, -0.006, -0.0002, 11000.0)}
    fid = np.array(list(FIDUCIALS.values()))
    marks, pixels = {}, {}
    for photo, (xr, yr) in (("L", (x1, y1)), ("R", (x2, y2))):
        xf, yf = unrefine(cam, xr, yr)
        u, v = to_pixels(aff[photo], xf, yf)
        pixels[photo] = (u + rng.normal(0, noise_px, n), v + rng.normal(0, noise_px, n))
        mu, mv = to_pixels(aff[photo], fid[:, 0], fid[:, 1])
        marks[photo] = (mu + rng.normal(0, noise_px, len(fid)),
                        mv + rng.normal(0, noise_px, len(fid)))
    return RawPair(cam, tuple(f"P{i + 1:02d}" for i in range(n)), t, bx, aff, marks, pixels,
                   {"L": (x1, y1), "R": (x2, y2)})
