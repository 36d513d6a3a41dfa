"""Synthetic stereo pairs for the orient tests (Kraus model system, Z up)."""

from __future__ import annotations

import numpy as np

from roorient.relative.iterate import project_pair

FOCAL = 153.0
BX = 90.0


def layout(seed: int = 1, n: int = 15, relief: float = 0.1, focal: float = FOCAL,
           bx: float = BX) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Points scattered over the overlap of a 23 cm photo pair, with relief."""
    rng = np.random.default_rng(seed)
    X = rng.uniform(-0.1 * bx, 1.1 * bx, n)
    Y = rng.uniform(-90.0, 90.0, n)
    Z = -focal * (1 + rng.uniform(-relief, relief, n))
    return X, Y, Z


def totals(by: float, bz: float, omega_deg: float, phi_deg: float,
           kappa_deg: float) -> np.ndarray:
    return np.array([by, bz, *np.radians([omega_deg, phi_deg, kappa_deg])])


def images(truth: np.ndarray, seed: int = 1, n: int = 15, relief: float = 0.1,
           focal: float = FOCAL, bx: float = BX) -> tuple[np.ndarray, ...]:
    X, Y, Z = layout(seed, n, relief, focal, bx)
    return project_pair(X, Y, Z, focal=focal, bx=bx, totals=truth)
