"""The canvas of roorient's pictures: matplotlib on demand, figure sizes, and the
pieces every picture shares (the model frame, point labels, titles, units).

matplotlib is imported inside ``matplotlib_module`` only, so importing this
module costs nothing and works without it.  Axes: the plan view of
``roorient.plot.draw`` (x along the base to the right, +y down the page).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np

from roorient.errors import RoorientError
from roorient.plot.data import ModelView

#: figure size in inches and resolution of the pictures (PNG: size * dpi pixels)
FIGSIZE: tuple[float, float] = (7.0, 7.5)
DPI: float = 100.0
SWEEP_FIGSIZE: tuple[float, float] = (8.0, 5.5)
#: both spellings: 'roorient[plot]' from the package index, '.[plot]' in a checkout (where
#: the README installs with `pip install .`; 'roorient[plot]' would fetch another copy)
INSTALL_HINT = ("plotting needs matplotlib: pip install 'roorient[plot]' (in a checkout of "
                "roorient: pip install '.[plot]')")


class PlottingUnavailable(RoorientError):
    """matplotlib is not installed (exit code 2, one line)."""

    exit_code = 2


def matplotlib_module() -> Any:
    """Import matplotlib, or raise PlottingUnavailable.

    The global backend is not touched (a caller's notebook keeps its own):
    every figure here gets its own Agg canvas in ``new_figure``.
    """
    try:
        import matplotlib
    except ImportError:
        raise PlottingUnavailable(INSTALL_HINT) from None
    return matplotlib


def require_matplotlib() -> None:
    """Raise ``PlottingUnavailable`` (one line, exit code 2) if matplotlib is missing."""
    matplotlib_module()


def new_figure(figsize: tuple[float, float] = FIGSIZE, dpi: float = DPI) -> Any:
    """A Figure on its own Agg canvas (no pyplot), with constrained layout."""
    matplotlib_module()
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=figsize, dpi=dpi, layout="constrained")
    FigureCanvasAgg(fig)
    return fig


# ------------------------------------------------------------- the drawing


def residual_unit(unit: str) -> tuple[str, float]:
    """The unit residuals are shown in and its factor from the length unit."""
    u = unit.lower()
    if u == "mm":
        return "µm", 1e3
    if u == "m":
        return "mm", 1e3
    if u in ("µm", "um"):
        return "µm", 1.0
    return unit, 1.0


def nice_step(value: float) -> float:
    """The largest 1, 2 or 5 × 10^k not above value."""
    if not value > 0 or not math.isfinite(value):
        return 1.0
    e = math.floor(math.log10(value))
    for m in (5.0, 2.0, 1.0):
        if m * 10.0**e <= value * (1 + 1e-12):
            return m * 10.0**e
    return 10.0**e


def fmt(v: float | None, digits: int = 4) -> str:
    return "—" if v is None or not math.isfinite(v) else f"{v:.{digits}g}"


def arrow_scale(view: ModelView, fraction: float = 0.2) -> float:
    """Model length per length of residual: the largest |v| becomes about
    ``fraction`` of the model's extent, rounded down to a 1-2-5 number of
    model units per residual unit."""
    assert view.v is not None
    ru, f = residual_unit(view.unit)
    extent = max(view.base, float(np.ptp(np.append(view.y, 0.0))), 1e-300)
    vmax = float(np.max(np.abs(view.v))) if view.v.size else 0.0
    if not vmax > 0:
        return 1.0 * f
    per_res_unit = nice_step(fraction * extent / (vmax * f))  # model units per residual unit
    return per_res_unit * f


def unit_label(unit: str) -> str:
    return "" if unit == "unspecified" else f" [{unit}]"


def draw_frame(ax: Any, view: ModelView) -> None:
    """Base, projection centres, rotation centre, axes, plan orientation."""
    b = view.base
    u = unit_label(view.unit)
    ax.plot([0.0, b], [0.0, 0.0], color="0.35", lw=2.5, zorder=1, solid_capstyle="butt",
            label=f"base b = {fmt(b)}{u}")
    ax.plot([0.0, b], [0.0, 0.0], ls="none", marker="^", ms=11, mfc="none", mec="black",
            mew=1.5, zorder=4, label="projection centres O′ (0, 0), O″ (b, 0)", gid="centres")
    ax.annotate("O′", (0.0, 0.0), xytext=(-16, 6), textcoords="offset points", fontsize=9)
    ax.annotate("O″", (b, 0.0), xytext=(7, 6), textcoords="offset points", fontsize=9)
    x_d, y_d, z_d = view.centre
    ax.plot([x_d], [y_d], ls="none", marker="+", ms=16, mew=2.2, color="darkgreen",
            zorder=5, gid="rotation-centre",
            label=f"rotation centre x_d = {fmt(x_d)}, y_d = {fmt(y_d)} (z_d = {fmt(z_d)})")
    ax.set_aspect("equal", adjustable="box")
    ax.set_xlabel(f"x{u}  along the base, flight direction →")
    ax.set_ylabel(f"y{u}  (+y downwards = right of the flight)")
    ax.grid(True, color="0.9", lw=0.6, zorder=0)
    ax.set_axisbelow(True)
    ymin = min(float(np.min(view.y)), 0.0)
    ymax = max(float(np.max(view.y)), 0.0)
    xmin = min(float(np.min(view.x)), 0.0)
    xmax = max(float(np.max(view.x)), b)
    pad = 0.12 * max(xmax - xmin, ymax - ymin, 1e-300)
    ax.set_xlim(xmin - pad, xmax + pad)
    ax.set_ylim(ymax + pad, ymin - pad)  # inverted: +y down, the plan view from above


def draw_labels(ax: Any, view: ModelView, texts: Sequence[str] | None = None) -> None:
    from matplotlib import patheffects

    halo = [patheffects.withStroke(linewidth=2.5, foreground="white")]
    for i, pid in enumerate(view.points):
        t = pid if texts is None else texts[i]
        ax.annotate(t, (view.x[i], view.y[i]), xytext=(5, -4), textcoords="offset points",
                    fontsize=8, color="0.1", va="top", zorder=6, path_effects=halo)


def origin_text(view: ModelView) -> str:
    kind = "measured" if view.measured else "planned layout"
    return kind if not view.source else f"{kind}, {view.source}"


def subtitle(view: ModelView) -> str:
    f = view.n - 5
    parts = [f"N = {view.n}", f"f = {f}"]
    if view.measured:
        if view.weighting == "unit":
            ru, factor = residual_unit(view.unit)
            m0 = None if view.m0 is None else view.m0 * factor
            parts.append(f"m0 = {fmt(m0)}" + ("" if ru == "unspecified" else f" {ru}"))
        else:
            parts.append(f"m0 = {fmt(view.m0)} (ratio to σ)")
        if view.sigma0_source == "a priori":
            parts.append(f"σ0 = {fmt(view.sigma0)} a priori")
    return ",  ".join(parts)
