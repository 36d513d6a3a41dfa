"""Shared helpers for the tests."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parent.parent
SAMPLES = ROOT / "samples"


def gruber(b: float = 90.0, k: float = 80.0) -> tuple[np.ndarray, np.ndarray]:
    """The six von Gruber positions (section 2.1)."""
    return np.array([0.0, b, 0.0, b, 0.0, b]), np.array([0.0, 0.0, k, k, -k, -k])


def twelve(b: float = 90.0, k: float = 80.0, e: float = 30.0) -> tuple[np.ndarray, np.ndarray]:
    """Section 2.2: d = d' = 0, e' = e, n = 2 (points at x = 0, e, b - e, b; y = 0, +-k)."""
    xs = np.array([0.0, e, b - e, b])
    x = np.repeat(xs, 3)
    y = np.tile([0.0, k, -k], 4)
    return x, y


#: base-centred elements of the synthetic models (lengths in mm, angles in rad)
TRUTH = np.array([0.012, -0.018, 1.2e-4, -2.1e-4, 1.6e-4])


def random_model(n: int, seed: int, noise: float = 1.0):
    """A seeded model with relief and per-point sigma: b, x, y, z, py, sigma.

    py carries normal noise of ``noise`` times each point's sigma (0: exact).
    """
    from roorient.model import base_centre, predicted_parallax

    rng = np.random.default_rng(seed)
    b = 90.0
    x = rng.uniform(-5, b + 5, n)
    y = rng.uniform(-85, 85, n)
    z = 152.0 + rng.uniform(-12, 12, n)
    sigma = rng.uniform(0.002, 0.005, n)
    py = predicted_parallax(TRUTH, x, y, z, base_centre(b)) + rng.normal(0, 1, n) * sigma * noise
    return b, x, y, z, py, sigma


def run(args, capsys):
    """Run the CLI in-process; return (exit code, stdout, stderr)."""
    from roorient.cli.main import main

    with pytest.raises(SystemExit) as exc:
        main(args)
    out = capsys.readouterr()
    return exc.value.code, out.out, out.err


def write_csv(path: Path, text: str) -> Path:
    path.write_text(text, encoding="utf-8")
    return path


def parse_jsonl(text: str) -> list[dict]:
    return [json.loads(line) for line in text.splitlines() if line.strip()]


@pytest.fixture
def schema() -> dict:
    from roorient.result import record_schema

    return record_schema()


def printed(value: float, text: str) -> bool:
    """True when ``value`` reproduces a published number ``text`` to its printed digits.

    The value must lie within half a unit of the last printed digit of ``text``
    (``0.059988375432533``: within 5e-16; ``1.15148e-10``: within 5e-16), with a
    relative 1e-9 of that half unit for a value that falls on the rounding boundary.
    A comparison of ``f"{value:.15f}"`` with the text would instead depend on the last
    bits of the processor's floating-point kernels (tests must pass on any machine).
    """
    mantissa, _, exponent = text.lower().partition("e")
    decimals = len(mantissa.partition(".")[2])
    half = 0.5 * 10.0 ** (int(exponent or 0) - decimals)
    return abs(value - float(text)) <= half * (1 + 1e-9)
