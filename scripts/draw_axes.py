"""Draw docs/axes.png: roorient's model axes and the signs of p_y and the elements.

    python scripts/draw_axes.py [-o docs/axes.png]

Two views of one stereo model (the paper's conventions, see docs/conventions.md):

* left, plan view from the cameras looking down (as `roorient plot` draws a
  model): x along the base from O' (0, 0) to O'' (b, 0), +y to the right of the
  flight, which is *down* the page when x points right;
* right, section along the base: z towards the nadir, positive below the
  projection centres.

Needs matplotlib (the test extra or `pip install 'roorient[plot]'`).
"""

from __future__ import annotations

import argparse
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.patches import FancyArrowPatch  # noqa: E402

ROOT = Path(__file__).resolve().parent.parent
B, K, Z = 90.0, 80.0, 152.0
AXIS = dict(arrowstyle="-|>", mutation_scale=16, lw=1.6, color="black")
ELEM = dict(arrowstyle="-|>", mutation_scale=13, lw=1.8, color="tab:red")


def arrow(ax, p, q, **style):
    ax.add_patch(FancyArrowPatch(p, q, **style))


def plan(ax) -> None:
    ax.set_title("plan view, seen from the cameras (as roorient plot)", fontsize=10)
    ax.set_xlim(-30, 150)
    ax.set_ylim(135, -105)              # +y downwards on the page
    ax.set_aspect("equal")
    ax.axis("off")
    # model area and the six von Gruber positions
    ax.add_patch(plt.Rectangle((0, -K), B, 2 * K, fill=False, ls=":", color="0.6"))
    for x in (0, B):
        for y in (-K, 0, K):
            ax.plot(x, y, "o", ms=4, color="0.55")
    ax.plot([0, B], [0, 0], color="tab:blue", lw=3, solid_capstyle="butt")
    ax.text(B / 2, -6, "base b", color="tab:blue", ha="center", va="bottom", fontsize=9)
    for x, name in ((0, "O′ (0, 0)"), (B, "O″ (b, 0)")):
        ax.plot(x, 0, "s", ms=8, color="tab:blue")
        ax.text(x - 3, 5, name, ha="right", va="top", fontsize=9, color="tab:blue")
    # axes
    arrow(ax, (0, 0), (128, 0), **AXIS)
    ax.text(131, 0, "x", fontsize=13, va="center", style="italic")
    arrow(ax, (0, 0), (0, 100), **AXIS)
    ax.text(3, 102, "y  (right of the flight)", fontsize=13, ha="left", va="top",
            style="italic")
    ax.text(-22, -2, "z ⊗\n(into the page,\nto the nadir)", fontsize=8, ha="center", va="bottom")
    arrow(ax, (20, -98), (70, -98), arrowstyle="-|>", mutation_scale=12, lw=1.2, color="0.4")
    ax.text(45, -101, "flight", fontsize=8, ha="center", va="bottom", color="0.4")
    # elements at the right projection centre
    arrow(ax, (B + 4, 0), (B + 4, 32), **ELEM)
    ax.text(B + 7, 30, "db_y > 0: right rays\nshift to +y", fontsize=8, color="tab:red",
            va="center")
    arrow(ax, (B + 2, K - 28), (B + 2, K - 4), **ELEM)
    ax.text(B + 7, K - 16, "dκ > 0: beyond the centre\n(x > x_d) points move to +y",
            fontsize=8, color="tab:red", va="center")
    arrow(ax, (4, K - 4), (4, K - 28), **ELEM)
    ax.text(-3, K - 16, "…and before it\n(x < x_d) to −y", fontsize=8, color="tab:red",
            va="center", ha="right")
    ax.plot(B / 2, 0, "+", ms=12, mew=2, color="tab:green")
    ax.text(B / 2 - 5, 24, "rotation centre\n(x_d = b/2 on the\npaper's layouts)",
            fontsize=8, color="tab:green", ha="center", va="top")
    ax.text(B / 2, 122, "p_y = y(right ray) − y(left ray) at the point", fontsize=9,
            ha="center", va="top")


def section(ax) -> None:
    ax.set_title("section along the base", fontsize=10)
    ax.set_xlim(-30, 150)
    ax.set_ylim(215, -75)               # +z downwards (towards the nadir)
    ax.set_aspect("equal")
    ax.axis("off")
    ax.fill_between([-20, 130], [Z, Z], [Z + 30, Z + 30], color="0.9")
    ax.plot([-20, 130], [Z, Z], color="0.5")
    ax.text(125, Z + 5, "ground", fontsize=8, ha="right", va="top", color="0.35")
    px = 60.0
    for x in (0, B):
        ax.plot([x, px], [0, Z], color="0.6", lw=0.8)
    ax.plot(px, Z, "o", ms=5, color="0.3")
    ax.text(px + 3, Z - 3, "point (x, y, z), z > 0", fontsize=8, va="bottom")
    ax.plot([0, B], [0, 0], color="tab:blue", lw=3, solid_capstyle="butt")
    for x, name in ((0, "O′"), (B, "O″")):
        ax.plot(x, 0, "s", ms=8, color="tab:blue")
        ax.text(x, -9, name, ha="center", va="bottom", fontsize=9, color="tab:blue")
    arrow(ax, (0, 0), (128, 0), **AXIS)
    ax.text(131, 0, "x", fontsize=13, va="center", style="italic")
    arrow(ax, (0, 0), (0, 190), **AXIS)
    ax.text(0, 196, "z (to the nadir)", fontsize=11, ha="center", va="top", style="italic")
    ax.text(-4, -6, "y ⊙ (out of the page)", fontsize=8, ha="right", va="bottom")
    ax.annotate("", (-10, Z), (-10, 0), arrowprops=dict(arrowstyle="<->", color="0.4"))
    ax.text(-13, Z / 2, "z", fontsize=10, ha="right", va="center", color="0.4",
            style="italic")
    arrow(ax, (B + 6, 0), (B + 6, 34), **ELEM)
    ax.text(B + 10, 17, "db_z > 0: O″\nmoves down\n(to the nadir)", fontsize=8,
            color="tab:red", va="center")
    ax.text(B / 2, -45, "the elements are the right projector's departure;\n"
            "to clear the parallax apply their negatives", fontsize=8, ha="center",
            va="bottom", color="tab:red")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("-o", "--output", default=str(ROOT / "docs" / "axes.png"))
    args = parser.parse_args()
    fig, (a, b) = plt.subplots(1, 2, figsize=(11, 5.2), layout="constrained")
    plan(a)
    section(b)
    fig.savefig(args.output, dpi=100, metadata={"Software": None})
    print(args.output)


if __name__ == "__main__":
    main()
