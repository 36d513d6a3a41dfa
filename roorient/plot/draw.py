"""Pictures: residuals over the model, a layout with its reliability, Figure 2.

With ``roorient.plot.canvas`` this is the only module of roorient that imports
matplotlib, and it does so inside the functions that draw, so ``import
roorient.plot.draw`` costs nothing and works without matplotlib.  The figures are built on the Agg
canvas (no display, no pyplot state) and returned as ``matplotlib.figure.Figure``
objects; saving them is the caller's business (the CLI writes them atomically).

Plot orientation (the model seen from above, as on the photographs):
roorient's model axes have x along the base (the flight direction), z toward
the nadir and y to the right of the flight direction (``roorient.model``).
Looking down from the cameras with x to the right on the page, +z points into
the page, and a right-handed y then points *down* the page.  The y axis is
therefore drawn increasing downwards: the picture is the plan view of the
model, not a mirror image of it.  Both axes have the same scale.

Residual arrows: v = A x - p_y (the correction that makes the reading fit) is
a y-parallax, so it is drawn as an arrow along y from the point, v times a
stated arrow scale (e.g. "1 µm = 5 mm": one micrometre of residual is five
millimetres of model).
"""

from __future__ import annotations

import math
import re
from collections.abc import Mapping
from typing import Any

import numpy as np

from roorient.plot.canvas import (  # noqa: F401  (DPI, FIGSIZE ... re-exported)
    DPI,
    FIGSIZE,
    INSTALL_HINT,
    SWEEP_FIGSIZE,
    PlottingUnavailable,
    arrow_scale,
    draw_frame,
    draw_labels,
    fmt,
    matplotlib_module,
    new_figure,
    nice_step,
    origin_text,
    require_matplotlib,
    residual_unit,
    subtitle,
    unit_label,
)
from roorient.plot.data import (  # noqa: F401  (the data of the pictures, re-exported)
    ALPHA0,
    BETA,
    ModelView,
    delta0,
    layout_view,
    minimal_detectable_bias,
    redundancy_numbers,
    view_from_record,
)


def residual_figure(
    view: ModelView,
    *,
    scale: float | None = None,
    figsize: tuple[float, float] = FIGSIZE,
    dpi: float = DPI,
) -> Any:
    """The residual plot of one adjusted model; returns the Figure.

    One arrow (a ``FancyArrowPatch`` with gid ``residual:<point>``) per point;
    one marker per flagged point in the collections with gid ``outliers`` and
    ``weak`` (present only when the record has the statistics fields).
    ``scale`` is model length per residual length (default: ``arrow_scale``).
    """
    if view.v is None:
        raise ValueError("residual_figure needs a measured model (view.v)")
    matplotlib_module()
    from matplotlib.lines import Line2D
    from matplotlib.patches import FancyArrowPatch

    fig = new_figure(figsize, dpi)
    ax = fig.add_subplot()
    draw_frame(ax, view)
    s = arrow_scale(view) if scale is None else float(scale)
    ru, f = residual_unit(view.unit)
    per = s / f  # model units per residual unit
    mu = "" if view.unit == "unspecified" else f" {view.unit}"
    scale_text = (f"1 {ru} = {fmt(per)}{mu}" if ru != view.unit
                  else f"residual × {fmt(per)}")
    ax.scatter(view.x, view.y, s=14, color="black", zorder=3, label="parallax points (id)")
    colour = "tab:blue"
    for i, pid in enumerate(view.points):
        x0, y0 = float(view.x[i]), float(view.y[i])
        arrow = FancyArrowPatch((x0, y0), (x0, y0 + float(view.v[i]) * s),
                                arrowstyle="-|>", mutation_scale=9, lw=1.4, color=colour,
                                shrinkA=0, shrinkB=0, zorder=4, gid=f"residual:{pid}")
        ax.add_patch(arrow)
    draw_labels(ax, view)
    handles, _ = ax.get_legend_handles_labels()
    handles.append(Line2D([], [], color=colour, marker=r"$\downarrow$", ls="none", ms=11,
                          label=f"residual v along y (arrow scale {scale_text})"))
    lv = view.levels or {}
    crit, weak_r = lv.get("critical_value"), lv.get("weak_r")
    test = {"baarda_w": "|w|", "pope_tau": "|τ|"}.get(str(view.test), "|test|")
    for flags, gid, marker, size, colour, label in (
        (view.outlier, "outliers", "o", 230, "tab:red",
         f"outlier ({test} > {fmt(crit, 3)})" if crit is not None else "outlier"),
        (view.weak, "weak", "s", 190, "tab:orange",
         f"weakly controlled (r < {fmt(weak_r)})" if weak_r is not None
         else "weakly controlled (small r)"),
        (view.uncontrolled, "uncontrolled", "D", 190, "tab:purple",
         "uncontrolled (r ≈ 0: a blunder here cannot be detected)"),
    ):
        if flags is not None and flags.any():
            handles.append(ax.scatter(view.x[flags], view.y[flags], s=size, marker=marker,
                                      facecolors="none", edgecolors=colour, linewidths=2.0,
                                      zorder=5, gid=gid, label=label))
    if view.rejected:
        rx = [r[1] for r in view.rejected]
        ry = [r[2] for r in view.rejected]
        handles.append(ax.scatter(rx, ry, s=120, marker="x", color="tab:red", linewidths=2.0,
                                  zorder=5, gid="rejected",
                                  label="rejected by the adjustment (no residual drawn)"))
        for pid, x, y in view.rejected:
            ax.annotate(pid, (x, y), xytext=(5, -4), textcoords="offset points", fontsize=8,
                        color="tab:red", va="top", zorder=6)
    _reference_arrow(ax, view, s, ru, f)
    fig.legend(handles=handles, loc="outside lower center", ncol=2, fontsize=8, frameon=False)
    fig.suptitle(f"Model {view.model}: residual y-parallaxes", fontsize=12, weight="bold")
    lines = [view.source or "adjusted",
             f"{subtitle(view)};  plan view from above (towards the nadir)"]
    lines += _test_lines(view, test)
    ax.set_title("\n".join(lines), fontsize=9)
    return fig


def _test_lines(view: ModelView, test: str) -> list[str]:
    """The statistics of the record in a line or two (nothing without them)."""
    import textwrap

    lv = view.levels or {}
    out = []
    parts = []
    crit = lv.get("critical_value")
    if (lv.get("largest") is not None and lv.get("largest_value") is not None
            and crit is not None and math.isfinite(float(crit))):
        parts.append(f"largest {test} = {abs(float(lv['largest_value'])):.2f} at point "
                     f"{lv['largest']} (critical {fmt(lv.get('critical_value'), 3)}, "
                     f"α0 = {fmt(lv.get('alpha0'))})")
    gt = view.global_test
    if gt is not None and gt.get("passed") is not None:
        parts.append(f"global test {'passed' if gt['passed'] else 'failed'} "
                     f"(p = {fmt(gt.get('p_value'), 2)})")
    if parts:
        out.append(";  ".join(parts))
    if lv.get("note"):
        out += textwrap.wrap(str(lv["note"]), 100)
    return out


def _reference_arrow(ax: Any, view: ModelView, s: float, ru: str, f: float) -> None:
    """A key arrow of a round residual size, drawn to the arrow scale, right of the axes.

    It lives in an ``AuxTransformBox`` on the data transform, so its length is
    in model units exactly like the residual arrows (and it also points along
    +y, downwards).
    """
    from matplotlib.offsetbox import AnchoredOffsetbox, AuxTransformBox, HPacker, TextArea
    from matplotlib.patches import FancyArrowPatch

    assert view.v is not None
    vmax = float(np.max(np.abs(view.v))) * f if view.v.size else 0.0
    ref = nice_step(vmax) if vmax > 0 else 1.0  # residual units
    length = ref / f * s
    box = AuxTransformBox(ax.transData)
    box.add_artist(FancyArrowPatch((0.0, 0.0), (0.0, length), arrowstyle="-|>",
                                   mutation_scale=9, lw=1.4, color="tab:blue", shrinkA=0,
                                   shrinkB=0, gid="reference-arrow"))
    text = TextArea(f"key:\n{fmt(ref)} {ru}", textprops={"fontsize": 8, "color": "0.2"})
    packed = HPacker(children=[box, text], align="center", pad=0, sep=4)
    anchored = AnchoredOffsetbox(loc="lower left", child=packed, frameon=False, pad=0.0,
                                 borderpad=0.0, bbox_to_anchor=(1.02, 0.0),
                                 bbox_transform=ax.transAxes)
    ax.add_artist(anchored)


def layout_figure(
    view: ModelView,
    show: str = "r",
    *,
    alpha0: float | None = None,
    beta: float | None = None,
    figsize: tuple[float, float] = FIGSIZE,
    dpi: float = DPI,
) -> Any:
    """A layout with the redundancy number (``show="r"``) or the MDB of each point.

    The points are one scatter collection (gid ``points``) coloured by the
    quantity, with a colour bar; each point is labelled with its id and value.
    """
    matplotlib_module()
    fig = new_figure(figsize, dpi)
    ax = fig.add_subplot()
    draw_frame(ax, view)
    r = redundancy_numbers(view)
    if show == "r":
        values = r
        cmap, vmin, vmax = "viridis", 0.0, 1.0
        what = "redundancy number r_i"
        cbar_label = "redundancy number r_i = 1 − p_i a_i Q a_iᵀ (0 uncontrolled … 1 fully)"
        texts = [f"{pid}\n{val:.2f}" for pid, val in zip(view.points, values)]
        note = f"Σ r_i = {float(np.sum(r)):.2f} = f"
    elif show == "mdb":
        mdb, d0, alpha0, beta, rel = minimal_detectable_bias(view, alpha0, beta)
        ru, fct = residual_unit(view.unit)
        values = mdb if rel else mdb * fct
        finite = values[np.isfinite(values)]
        cmap = "plasma"
        vmin = float(np.min(finite)) if finite.size else 0.0
        vmax = float(np.max(finite)) if finite.size else 1.0
        what = "minimal detectable bias (MDB)"
        unit = "σ0" if rel else ru
        cbar_label = (f"MDB [{unit}] = δ0·σ0/√(p_i r_i), δ0 = {d0:.2f} "
                      f"(α0 = {alpha0:g}, β = {beta:.2f})")
        texts = [f"{pid}\n{val:#.3g}" if np.isfinite(val) else f"{pid}\n∞ (uncontrolled)"
                 for pid, val in zip(view.points, values)]
        note = (f"σ0 = {fmt(view.sigma0)} ({view.sigma0_source})" if not rel
                else "σ0 not given: MDB in units of σ0")
    else:
        raise ValueError(f"show={show!r}; expected 'r' or 'mdb'")
    plotted = np.where(np.isfinite(values), values, vmax)
    sc = ax.scatter(view.x, view.y, c=plotted, cmap=cmap, vmin=vmin, vmax=vmax, s=90,
                    edgecolors="black", linewidths=0.6, zorder=3, gid="points",
                    label="points, coloured by " + ("r_i" if show == "r" else "MDB"))
    draw_labels(ax, view, texts)
    cb = fig.colorbar(sc, ax=ax, shrink=0.85, pad=0.02)
    cb.set_label(cbar_label, fontsize=8)
    fig.legend(loc="outside lower center", ncol=2, fontsize=8, frameon=False)
    fig.suptitle(f"{'Model' if view.measured else 'Layout'} {view.model}: {what} of each point",
                 fontsize=12, weight="bold")
    ax.set_title(f"{origin_text(view)};  {note}\n{subtitle(view)};  plan view from above "
                 "(towards the nadir)", fontsize=9)
    return fig


#: the coefficients of eq. (20) and what they scale
SWEEP_CURVES: tuple[tuple[str, str, str], ...] = (
    ("a_bz", "a_bz", "√Q_bzbz = a_bz · z/k"),
    ("a_kappa", "a_κ", "√Q_κκ = a_κ / b"),
    ("a_phi", "a_φ", "√Q_φφ = a_φ · z/(k b)"),
    ("a_omega", "a_ω", "√Q_ωω = a_ω · z/k²"),
)


def sweep_figure(
    sweep: Mapping[str, Any],
    *,
    figsize: tuple[float, float] = SWEEP_FIGSIZE,
    dpi: float = DPI,
) -> Any:
    """Figure 2 of the paper from a ``design --sweep`` document (roorient/sweep/1).

    One line (gid ``sweep:<name>``) per coefficient a_bz, a_κ, a_φ, a_ω of
    eq. (20) against t (t = 0 case A, t = 1 case M).
    """
    matplotlib_module()
    steps = sweep["steps"]
    t = np.array([float(s["t"]) for s in steps])
    fig = new_figure(figsize, dpi)
    ax = fig.add_subplot()
    extremes = sweep.get("extremes") or {}
    markers = ("o", "s", "^", "D")
    for (key, pretty, meaning), mk in zip(SWEEP_CURVES, markers):
        vals = np.array([np.nan if s.get(key) is None else float(s[key]) for s in steps])
        label = f"{pretty}:  {meaning}"
        if key in extremes:
            label += f"  ({extremes[key]})"
        (line,) = ax.plot(t, vals, marker=mk, ms=4, lw=1.6, label=label, gid=f"sweep:{key}")
        where = re.search(r"interior (?:minimum|maximum) at t=([0-9.eE+-]+)",
                          str(extremes.get(key, "")))
        if where:
            ax.axvline(float(where.group(1)), color=line.get_color(), ls=":", lw=1.2,
                       gid=f"extreme:{key}")
    ax.set_xlim(min(0.0, float(t.min())), max(1.0, float(t.max())))
    ax.set_ylim(bottom=0.0)
    ticks = [0.0, 0.2, 0.4, 0.6, 0.8, 1.0]
    ax.set_xticks(ticks, ["0\ncase A"] + [f"{v:.1f}" for v in ticks[1:-1]] + ["1\ncase M"])
    ax.set_xlabel("t: the four areas grow from case A (t = 0) to case M (t = 1)")
    ax.set_ylabel("coefficient of eq. (20) (dimensionless)")
    ax.grid(True, color="0.9", lw=0.6)
    ax.legend(loc="best", fontsize=8)
    n = sweep.get("n", "?")
    fig.suptitle(f"Figure 2: weight numbers against the distribution of points, N = {n}",
                 fontsize=12, weight="bold")
    sub = [str(sweep["parametrisation"])] if sweep.get("parametrisation") else []
    dims = [f"{key} = {fmt(float(sweep[key]))}" for key in ("b", "k", "z")
            if isinstance(sweep.get(key), (int, float))]
    if dims:
        sub.append(", ".join(dims) + " (flat terrain: the coefficients do not depend on them)")
    if sub:
        ax.set_title("\n".join(sub), fontsize=8)
    return fig


def growth_figure(views: Any, *, figsize: tuple[float, float] = (9.0, 3.8),
                  dpi: float = DPI) -> Any:
    """The predicted growth of the std along a strip (``design --strip K`` records,
    ``roorient.plot.growth``): left the projection centres' sZ (solid) and sX (dashed),
    right the rotations' sω (solid) and sφ (dashed), one colour per record, with the
    k^1.5 and k^0.5 lines of successive connection through the first record's first
    value and the --target line.  Lines have gids ``growth:<N>:<name>``."""
    from roorient.plot.growth import power_law

    matplotlib_module()
    strips = [v for v in views if v.centres is not None]
    if strips:  # a strip as oriented: its centres with their error ellipses beside
        figsize = (figsize[0] * 1.5, figsize[1] + 0.6)
    fig = new_figure(figsize, dpi)
    ax1, ax2, *ax3 = fig.subplots(1, 3 if strips else 2)
    if strips:
        from roorient.plot.vectors import strip_centres

        strip_centres(ax3[0], strips[0])
    first = views[0]
    rad = first.angle_unit == "rad"
    af, au = (1e3, "mrad") if rad else (1.0, first.angle_unit)
    markers = ("o", "s", "^", "D", "v")
    for view, mk in zip(views, markers * (len(views) // len(markers) + 1)):
        (line,) = ax1.plot(view.k, view.centre["sZ"], marker=mk, ms=4,
                           label=f"{view.label}: sZ", gid=f"growth:{view.n}:sZ")
        ax1.plot(view.k, view.centre["sX"], ls="--", color=line.get_color(), lw=1.0,
                 label=f"{view.label}: sX", gid=f"growth:{view.n}:sX")
        ax2.plot(view.k, view.rotation["somega"] * af, marker=mk, ms=4,
                 color=line.get_color(), label=f"{view.label}: sω",
                 gid=f"growth:{view.n}:somega")
        ax2.plot(view.k, view.rotation["sphi"] * af, ls="--", color=line.get_color(), lw=1.0,
                 label=f"{view.label}: sφ", gid=f"growth:{view.n}:sphi")
    ax1.plot(first.k, power_law(first.k, first.centre["sZ"], 1.5), "k:", label="∝ k^1.5",
             gid="growth:reference:1.5")
    ax2.plot(first.k, power_law(first.k, first.rotation["somega"] * af, 0.5), "k:",
             label="∝ k^0.5", gid="growth:reference:0.5")
    if first.target is not None:
        ax1.axhline(first.target, color="red", ls="-.", lw=1.0, gid="growth:target",
                    label=f"target {fmt(first.target)}")
    unit = first.length_unit
    ax1.set(xlabel="models from the first photo k",
            ylabel=f"std of the centre [{unit}]" if unit else "std of the centre",
            title="projection centres")
    ax2.set(xlabel="models from the first photo k", ylabel=f"std of the angle [{au}]",
            title="rotations")
    for ax in (ax1, ax2):
        ax.grid(True, color="0.9", lw=0.6)
        ax.legend(fontsize=7)
    if any(v.name for v in views):  # a strip as oriented (beside a prediction)
        fig.suptitle(f"std along a strip of {int(first.k.max())} models: as oriented "
                     "(roorient strip) and as predicted (design --strip)", fontsize=10)
    else:
        fig.suptitle(f"predicted std along a strip of {int(first.k.max())} models (image "
                     f"std {fmt(first.sigma0)} {unit}, model scale)", fontsize=10)
    return fig
