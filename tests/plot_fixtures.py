"""Inputs for the plot tests, computed here (no typed-in results)."""

from __future__ import annotations

import json
import struct
from pathlib import Path

import numpy as np


def section2_twenty(b: float, k: float, z: float, t: float) -> tuple[np.ndarray, np.ndarray]:
    """The 20-point layout of section 2 with areas t·(e_M × d_M), e_M = b/3, d_M = k/2.

    Four corner areas of 2 × 2 points (d' = d, e' = e) and four base points.
    With t = 0 the points of an area coincide (case A).
    """
    e, d = t * b / 3.0, t * k / 2.0
    xs, ys = [], []
    for x0, sx in ((0.0, 1.0), (b, -1.0)):
        for y0 in (k, -k):
            for dx in (0.0, e):
                for dy in (0.0, d):
                    xs.append(x0 + sx * dx)
                    ys.append(y0 - np.sign(y0) * dy)
        for dx in (0.0, e):
            xs.append(x0 + sx * dx)
            ys.append(0.0)
    return np.array(xs), np.array(ys)


def coefficients(x: np.ndarray, y: np.ndarray, b: float, k: float, z: float) -> dict:
    """Eq. (20) coefficients from Q = (AᵀA)⁻¹ about the diagonal centre (flat terrain)."""
    from roorient.model import design_matrix, diagonal_centre

    zz = np.full_like(x, z)
    a = design_matrix(x, y, zz, diagonal_centre(x, y, zz))
    q = np.linalg.inv(a.T @ a)
    sq = np.sqrt(np.diag(q))
    return {
        "a_bz": sq[1] * k / z, "a_kappa": sq[2] * b, "a_phi": sq[3] * k * b / z,
        "a_omega": sq[4] * k * k / z,
        "Q": {"db_z": q[1, 1], "dkappa": q[2, 2], "dphi": q[3, 3], "domega": q[4, 4]},
    }


def sweep_document(steps: int = 5, b: float = 90.0, k: float = 80.0, z: float = 152.0) -> dict:
    """A roorient/sweep/1 document computed from the layouts above."""
    out = []
    for t in np.linspace(0.0, 1.0, steps):
        x, y = section2_twenty(b, k, z, float(t))
        c = coefficients(x, y, b, k, z)
        out.append({"t": float(t), "d": float(t * k / 2), "e": float(t * b / 3), **c})
    return {"schema": "roorient/sweep/1", "n": 20, "b": b, "k": k, "z": z, "steps": out,
            "extremes": {}}


def write_sweep(path: Path, steps: int = 5) -> Path:
    path.write_text(json.dumps(sweep_document(steps)), encoding="utf-8")
    return path


def png_size(path: Path) -> tuple[int, int]:
    """Width and height from the IHDR chunk; asserts the PNG signature."""
    data = path.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n", "not a PNG signature"
    assert data[12:16] == b"IHDR"
    w, h = struct.unpack(">II", data[16:24])
    return int(w), int(h)
