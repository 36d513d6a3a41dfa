"""Drawing the record views of ``roorient.plot.records``: points, residual vectors with a
scale bar, bars of height residuals, labels that do not overlap.

matplotlib is reached only through ``roorient.plot.canvas.new_figure`` (its own Agg
canvas); this module calls methods of the figure and its axes and imports nothing of
matplotlib itself.  Every artist has a gid (``points:left``, ``vectors:right``,
``label:P01``, ``key:vectors:right``, ``bars:control``, ...) so that a test can find
what was drawn in an SVG.

Vector scale: per panel, the longest vector is drawn about ``FRACTION`` of the panel's
extent, rounded down to a 1-2-5 number of plot units per vector unit; the key arrow
(the scale bar) is a 1-2-5 length near the longest vector, with its length in the
vector's unit written beside it, and the scale is stated in the legend.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from roorient.plot.canvas import DPI, new_figure, nice_step
from roorient.plot.records import Panel, RecordView, VectorSet

#: the longest vector of a panel is about this fraction of the panel's extent
FRACTION = 0.12
COLOURS = {"vectors:left": "tab:red", "vectors:right": "tab:red", "vectors": "tab:red",
           "vectors:control": "tab:blue", "vectors:check": "tab:red",
           "bars:control": "tab:blue", "bars:check": "tab:red"}
MARKERS = {"points:control": ("tab:blue", 70), "points:check": ("tab:red", 60),
           "centres": ("black", 80), "fiducials": ("black", 120)}
#: longest vectors of two sets of a panel more than this factor apart: a scale each
SEPARATE = 5.0
#: the label offsets tried, in points, before a label is left out (it would overlap)
OFFSETS = ((5, 4), (5, -10), (-14, 4), (-14, -10), (8, 12), (8, -18), (-20, 12), (-20, -18))


def _extent(panel: Panel) -> tuple[float, float, float, float]:
    xs = [s.x for s in panel.points] + [v.x for v in panel.vectors]
    ys = [s.y for s in panel.points] + [v.y for v in panel.vectors]
    x = np.concatenate(xs) if xs else np.zeros(1)
    y = np.concatenate(ys) if ys else np.zeros(1)
    x, y = x[np.isfinite(x)], y[np.isfinite(y)]
    if panel.frame is not None:
        x = np.append(x, panel.frame[:2])
        y = np.append(y, panel.frame[2:])
    if panel.centre_mark:
        x, y = np.append(x, 0.0), np.append(y, 0.0)
    return float(x.min()), float(x.max()), float(y.min()), float(y.max())


def _longest(vs: VectorSet) -> float:
    n = np.hypot(vs.u, vs.v)
    return float(np.nanmax(n)) if n.size and np.isfinite(n).any() else 0.0


def vector_scales(panel: Panel) -> list[float]:
    """Plot units per vector unit, per vector set: the longest vector about FRACTION of
    the extent.  One scale for the panel, unless its sets' longest vectors differ by more
    than SEPARATE (then each set gets its own, stated in its legend entry and key)."""
    x0, x1, y0, y1 = _extent(panel)
    extent = max(x1 - x0, y1 - y0, 1e-300)
    longest = [_longest(v) for v in panel.vectors]
    top = max(longest, default=0.0)
    positive = [m for m in longest if m > 0]
    if not top > 0:
        return [1.0] * len(longest)
    if min(positive) * SEPARATE >= top:
        return [nice_step(FRACTION * extent / top)] * len(longest)
    return [nice_step(FRACTION * extent / m) if m > 0 else 1.0 for m in longest]


def _key_length(vs: VectorSet) -> float:
    longest = _longest(vs)
    return nice_step(longest) if longest > 0 else 1.0


def _number(v: float) -> str:
    return f"{v:g}"


def _draw_vectors(ax: Any, vs: VectorSet, scale: float, key_y: float) -> None:
    colour = COLOURS.get(vs.gid, "tab:red")
    q = ax.quiver(vs.x, vs.y, vs.u * scale, vs.v * scale, angles="xy", scale_units="xy",
                  scale=1.0, color=colour, width=0.004, zorder=4, gid=vs.gid,
                  label=f"{vs.label}; arrows: 1 {vs.unit} = {_number(scale)} {vs.plot_unit}")
    key = _key_length(vs)
    ax.quiverkey(q, 0.70, key_y, key * scale, f"{_number(key)} {vs.unit}", labelpos="E",
                 coordinates="axes", color=colour, fontproperties={"size": 8},
                 gid=f"key:{vs.gid}")


def _labels(fig: Any, ax: Any, panel: Panel) -> None:
    """Point ids beside their points; a label that would overlap one already placed, or a
    point marker, tries the next offset and is left out when none is free."""
    renderer = fig.canvas.get_renderer()
    fig.draw_without_rendering()
    placed: list[Any] = []
    inside = ax.get_window_extent(renderer)
    for s in panel.points:
        if not s.labelled:
            continue
        for i, pid in enumerate(s.ids):
            if not (np.isfinite(s.x[i]) and np.isfinite(s.y[i])):
                continue
            for dx, dy in OFFSETS:
                t = ax.annotate(pid, (s.x[i], s.y[i]), xytext=(dx, dy),
                                textcoords="offset points", fontsize=7, color="0.15",
                                zorder=6, gid=f"label:{pid}",
                                bbox={"boxstyle": "square,pad=0.05", "fc": "white",
                                      "ec": "none", "alpha": 0.7})
                box = t.get_window_extent(renderer).expanded(1.15, 1.3)
                if (box.x0 >= inside.x0 and box.x1 <= inside.x1 and box.y0 >= inside.y0
                        and box.y1 <= inside.y1
                        and not any(box.overlaps(b) for b in placed)):
                    placed.append(box)
                    break
                t.remove()


def _plan(fig: Any, ax: Any, panel: Panel) -> None:
    x0, x1, y0, y1 = _extent(panel)
    pad = 0.10 * max(x1 - x0, y1 - y0, 1e-300)
    ax.set_xlim(x0 - pad, x1 + pad)
    ax.set_ylim(y0 - pad, y1 + 2.2 * pad)  # room for the scale bars at the top
    ax.set_aspect("equal", adjustable="box")
    ax.grid(True, color="0.9", lw=0.6, zorder=0)
    ax.set_axisbelow(True)
    if panel.frame is not None:
        fx0, fx1, fy0, fy1 = panel.frame
        ax.plot([fx0, fx1, fx1, fx0, fx0], [fy0, fy0, fy1, fy1, fy0], color="0.5", lw=0.8,
                ls="--", zorder=1, gid="format", label="the format (outermost fiducials)")
    if panel.centre_mark:
        ax.plot([0.0], [0.0], ls="none", marker="+", ms=12, mew=1.2, color="darkgreen",
                zorder=2, gid="principal-point", label="principal point (0, 0)")
    for s in panel.points:
        colour, size = MARKERS.get(s.gid, ("0.25", 18 if s.marker == "." else 30))
        if s.marker == "O":
            ax.scatter(s.x, s.y, s=160, facecolors="none", edgecolors="red", linewidths=1.4,
                       zorder=5, gid=s.gid, label=s.label)
            continue
        if s.values is not None and np.isfinite(s.values).any():
            sc = ax.scatter(s.x, s.y, c=s.values, cmap="viridis", s=14 if s.marker == "."
                            else 36, marker="o",
                            edgecolors="black", linewidths=0.4, zorder=3, gid=s.gid,
                            label=s.label)
            fig.colorbar(sc, ax=ax, shrink=0.7, label=s.value_label)
        else:
            ax.scatter(s.x, s.y, s=size, marker=s.marker, color=colour, zorder=3, gid=s.gid,
                       label=s.label, linewidths=1.2)
    for k, (vs, scale) in enumerate(zip(panel.vectors, vector_scales(panel))):
        _draw_vectors(ax, vs, scale, 0.96 - 0.06 * k)
    ax.set_xlabel(panel.xlabel)
    ax.set_ylabel(panel.ylabel)


def _bars(ax: Any, panel: Panel) -> None:
    ids: list[str] = []
    for b in panel.bars:
        ids += [i for i in b.ids if i not in ids]
    pos = {i: k for k, i in enumerate(ids)}
    width = 0.8 / max(len(panel.bars), 1)
    for j, b in enumerate(panel.bars):
        xs = np.array([pos[i] for i in b.ids], float) + (j - (len(panel.bars) - 1) / 2) * width
        ax.bar(xs, np.nan_to_num(b.values), width=width, color=COLOURS.get(b.gid, "0.4"),
               label=b.label, gid=b.gid, zorder=3)
    ax.axhline(0.0, color="0.3", lw=0.8)
    ax.set_xticks(range(len(ids)))
    ax.set_xticklabels(ids, rotation=90 if len(ids) > 8 else 0, fontsize=7)
    ax.grid(True, axis="y", color="0.9", lw=0.6, zorder=0)
    ax.set_axisbelow(True)
    ax.set_xlabel(panel.xlabel)
    ax.set_ylabel(panel.ylabel)
    ax.legend(fontsize=7, loc="best")


def record_figure(view: RecordView, *, dpi: float = DPI) -> Any:
    """A figure of one record view: its panels side by side (a plan panel with its own
    legend below it)."""
    n = len(view.panels)
    widths = [1.0 if not p.bars else 0.6 for p in view.panels]
    entries = max((len(p.points) + len(p.vectors) + 2 for p in view.panels if not p.bars),
                  default=0)
    fig = new_figure((max(5.2 * sum(widths) + 0.6, 6.4), 5.8 + 0.16 * entries), dpi)
    axes = fig.subplots(1, n, width_ratios=widths, squeeze=False)[0]
    fig.suptitle(f"{view.title}\n{view.subtitle}", fontsize=10)
    for ax, panel in zip(axes, view.panels):
        ax.set_title(panel.title, fontsize=9)
        if panel.bars:
            _bars(ax, panel)
        else:
            _plan(fig, ax, panel)
    for ax, panel in zip(axes, view.panels):
        if not panel.bars:
            _labels(fig, ax, panel)
            ax.legend(fontsize=7, loc="upper center", bbox_to_anchor=(0.5, -0.12),
                      ncols=1, frameon=False)
    return fig


def strip_centres(ax: Any, view: Any) -> None:
    """A strip's projection centres in plan (the strip system of ``roorient strip``: X
    along the first base, Z up, so Y, to the left of the flight, is drawn up) with their
    1σ error ellipses (semi-axes sX, sY; the record has no correlations), enlarged by a
    stated 1-2-5 factor so that the largest is about a third of the photo spacing.  gids
    ``strip:centres``, ``ellipse:<photo>``, ``label:<photo>``."""
    xyz, std = view.centres, view.centre_std
    spacing = float(np.median(np.abs(np.diff(xyz[:, 0])))) if len(xyz) > 1 else 1.0
    big = float(np.max(std[:, :2])) if std.size else 0.0
    factor = nice_step(0.33 * spacing / big) if big > 0 else 1.0
    t = np.linspace(0.0, 2.0 * np.pi, 73)
    for (x, y, _), (sx, sy, _), photo in zip(xyz, std, view.photos):
        ax.plot(x + factor * sx * np.cos(t), y + factor * sy * np.sin(t), color="tab:blue",
                lw=1.0, gid=f"ellipse:{photo}")
    ax.plot(xyz[:, 0], xyz[:, 1], ls="-", lw=0.6, color="0.6", marker="P", ms=7, mfc="black",
            mec="black", gid="strip:centres", label="projection centres")
    ax.plot([], [], color="tab:blue", lw=1.0,
            label=f"error ellipses sX, sY (1σ) × {factor:g}")
    for (x, y, _), (_, sy, _), photo in zip(xyz, std, view.photos):  # above its ellipse
        ax.annotate(photo, (x, y + factor * sy), xytext=(0, 4), textcoords="offset points",
                    fontsize=8, ha="center", va="bottom", gid=f"label:{photo}")
    unit = view.length_unit.split(" ")[0] if view.length_unit else ""
    reach = max(float(np.max(np.abs(xyz[:, 1]))) + factor * big, 0.25 * spacing)
    ax.set_ylim(-reach * 1.6, reach * 1.6)  # Z up, so +Y (left of the flight) is up
    ax.set(xlabel=f"X [{unit}] along the strip" if unit else "X along the strip",
           ylabel=f"Y [{unit}] (left of the flight)" if unit else "Y (left of the flight)",
           title="projection centres, plan")
    ax.grid(True, color="0.9", lw=0.6)
    ax.legend(fontsize=7, loc="upper left")
