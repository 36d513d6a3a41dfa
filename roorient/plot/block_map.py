"""The map of a planned block (a ``roorient design --block`` record, schema
roorient/design-block/1): two panels side by side, the points coloured by their
predicted sZ (left) and sXY = sqrt((sX^2 + sY^2) / 2) (right), the photos' centres
(small crosses), the full control (triangles) and the height control (squares).

Plan view: X along the strips to the right, Y up (a map, Z towards the viewer), metres.
Artists carry gids for tests: ``block:points:sZ``, ``block:points:sXY``,
``block:photos``, ``block:control``, ``block:height``, ``block:worst:sZ`` (the label of
the point with the largest sZ: the one the record's summary names).
"""

from __future__ import annotations

import json
from typing import Any

import numpy as np

from roorient.errors import InputError
from roorient.plot.canvas import DPI, matplotlib_module, new_figure

SCHEMA = "roorient/design-block/1"


def read_block_record(path: str) -> dict[str, Any] | None:
    """The record in ``path`` when it is a design --block record, else None."""
    try:
        with open(path, encoding="utf-8") as fh:
            head = fh.read(200)
            if SCHEMA not in head:
                return None
            fh.seek(0)
            rec = json.loads(fh.readline())
    except (OSError, UnicodeDecodeError, json.JSONDecodeError):
        return None
    if not isinstance(rec, dict) or rec.get("schema") != SCHEMA:
        return None
    if not rec.get("points") or not rec.get("photos"):
        raise InputError("a design --block record without points or photos; expected the "
                         "JSON of roorient design --block", source=path)
    return rec


def _worst(rec: dict[str, Any], sz: np.ndarray) -> int:
    """The point with the largest sZ: the record's own pick (``summary.sZ.at``, made by
    ``roorient.design.block_reliability.extreme``, the same on every machine where
    points' std differ only by rounding), else the first largest."""
    at = ((rec.get("summary") or {}).get("sZ") or {}).get("at") or {}
    names = [p["point"] for p in rec["points"]]
    if at.get("point") in names:
        return names.index(at["point"])
    return int(np.nanargmax(sz))


def block_figure(rec: dict[str, Any], *, figsize: tuple[float, float] = (12.0, 4.6),
                 dpi: float = DPI) -> Any:
    """The two maps of the block (see the module docstring)."""
    matplotlib_module()
    fig = new_figure(figsize, dpi)
    axes = fig.subplots(1, 2, sharey=True)
    pts = rec["points"]
    x = np.array([p["X"] for p in pts], float)
    y = np.array([p["Y"] for p in pts], float)

    def val(p: dict[str, Any], k: str) -> float:
        v = p.get(k)
        return float("nan") if v is None else float(v)

    sz = np.array([val(p, "sZ") for p in pts])
    sxy = np.sqrt((np.array([val(p, "sX") for p in pts]) ** 2
                   + np.array([val(p, "sY") for p in pts]) ** 2) / 2)
    roles = [p["role"] for p in pts]
    px = [p["X"] for p in rec["photos"]]
    py = [p["Y"] for p in rec["photos"]]
    bk = rec["block"]
    for ax, values, name in ((axes[0], sz, "sZ"), (axes[1], sxy, "sXY")):
        tie = np.array([r == "tie" for r in roles])
        sc = ax.scatter(x[tie], y[tie], c=values[tie] * 100.0, s=22, cmap="viridis",
                        gid=f"block:points:{name}", zorder=2)
        fig.colorbar(sc, ax=ax, label=f"{name} of the tie points [cm]", shrink=0.85)
        ax.plot(px, py, "+", color="black", ms=9, mew=0.8, gid="block:photos",
                label="photo centres", zorder=4)
        full = [i for i, r in enumerate(roles) if r in ("control", "horizontal")]
        height = [i for i, r in enumerate(roles) if r == "vertical"]
        ax.plot(x[full], y[full], "^", color="red", ms=8, mfc="none", mew=1.5,
                gid="block:control", label="control (X, Y, Z)", zorder=3)
        if height:
            ax.plot(x[height], y[height], "s", color="orange", ms=7, mfc="none", mew=1.5,
                    gid="block:height", label="height control", zorder=3)
        ax.set_aspect("equal")
        ax.set_xlabel("X along the strips [m]")
        ax.grid(True, color="0.92", lw=0.5)
        ax.set_title(f"predicted {name}")
    k = _worst(rec, sz)
    axes[0].annotate(f"{pts[k]['point']}: {sz[k] * 100:.1f} cm", (x[k], y[k]),
                     xytext=(6, 6), textcoords="offset points", fontsize=8,
                     gid="block:worst:sZ")
    axes[0].set_ylabel("Y across the strips [m]")
    axes[1].legend(loc="upper right", fontsize=7, framealpha=0.85)
    ctrl = bk["control"]
    fig.suptitle(f"block of {bk['strips']} x {bk['photos_per_strip']} photos, 1:"
                 f"{bk['scale']:g}, control {ctrl}, sigma image "
                 f"{bk['sigma_image'] * 1000:g} µm", fontsize=10)
    return fig
