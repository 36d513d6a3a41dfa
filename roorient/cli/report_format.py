"""Number and id formatting shared by the adjustment reports (``report``,
``report_verbose``): every model or point id goes through ``show_id``; numbers
below the rounding noise of their own computation print as 0 (``clean_num``).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from roorient.model import ANGLES, ELEMENTS
from roorient.units import angle_factor

PRETTY = {"db_y": "db_y", "db_z": "db_z", "dkappa": "dκ", "dphi": "dφ", "domega": "dω"}

#: relative rounding noise of a computed number (a few hundred ulps of its inputs)
NOISE = 1e-12


def num(v: Any, digits: int = 6) -> str:
    if v is None:
        return "—"
    return f"{v:.{digits}g}"


def scaled(values: Any, factor: Any) -> list[float | None]:
    return [None if not math.isfinite(v) else v
            for v in (np.asarray(values, float) * factor).tolist()]


def factors(angle_unit: str, elements: Any = None) -> np.ndarray:
    """Per element of ``elements`` (an ``ElementSet``; None: the dependent set): the
    factor from radians to ``angle_unit`` for an angle, 1 for a length."""
    fa = angle_factor(angle_unit)
    if elements is not None:
        out: np.ndarray = elements.factors(fa)
        return out
    return np.array([fa if name in ANGLES else 1.0 for name in ELEMENTS])


def value_of(v: float | None) -> float | None:
    return None if v is None or not math.isfinite(v) else v


def pairs(x: np.ndarray, std: np.ndarray | None, k: np.ndarray
          ) -> list[tuple[float | None, float | None]]:
    values = scaled(x, k)
    stds = [None] * len(values) if std is None else scaled(std, k)
    return list(zip(values, stds))


def show_id(value: Any) -> str:
    """A model or point id (or a message) as a table prints it: control characters shown
    escaped and rich markup escaped (``roorient.cli.output.printable``, issue 17 F14).
    Every id of a report goes through here."""
    from roorient.cli.output import printable

    return printable(value, markup=True)


def p_text(p: float) -> str:
    """A p-value after 'p ': '= 0.413', or '< 1e-300' when it underflows to 0 (never
    'p = 0')."""
    return "< 1e-300" if p <= 0 else f"= {num(p, 3)}"


def clean_num(v: float | None, noise: float, digits: int = 5) -> str:
    """v with ``digits`` significant digits; 0 when |v| is below ``noise`` (the
    rounding noise of its own computation)."""
    if v is None:
        return "—"
    if abs(v) <= noise:
        return "0"
    return f"{v:.{digits}g}"


def fixed(v: float, noise: float, decimals: int) -> str:
    """v with ``decimals`` decimals; 0 when |v| is below ``noise``."""
    return "0" if abs(v) <= noise else f"{v:.{decimals}f}"
