"""Draw docs/strip-growth.png: the predicted std of the projection centres along a strip of
10 models (``roorient.design.strip_growth``, as ``roorient design --strip 10`` computes it)
for the paper's layouts N = 6, 20 and 42 (case M, b = 90, k = 80, z = 152 mm) with an
image std of 0.005 mm, and the k^1.5 and k^0.5 lines of successive connection.

    python scripts/draw_strip_growth.py [-o docs/strip-growth.png]

Needs matplotlib (the test extra or `pip install 'roorient[plot]'`).
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

from roorient.design.layouts import paper_layout
from roorient.design.strip_growth import strip_growth

K = 10
SIGMA = 0.005


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("-o", "--output", default=str(Path(__file__).resolve().parent.parent
                                                  / "docs" / "strip-growth.png"))
    args = ap.parse_args()
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(9.0, 3.8))
    for n, style in ((6, "o-"), (20, "s-"), (42, "^-")):
        g = strip_growth(paper_layout(n, "M", 90.0, 80.0, 152.0, unit="mm"), K, SIGMA)
        k = np.array([r["models"] for r in g.rows], float)
        ax1.plot(k, [r["sZ"] for r in g.rows], style, label=f"N = {n}: sZ", ms=4)
        ax2.plot(k, [r["somega"] * 1e3 for r in g.rows], style, label=f"N = {n}: sω", ms=4)
        if n == 20:
            ax1.plot(k, g.rows[0]["sZ"] * k**1.5, "k:", label="∝ k^1.5")
            ax2.plot(k, g.rows[0]["somega"] * 1e3 * k**0.5, "k:", label="∝ k^0.5")
    ax1.set(xlabel="models from the first photo k", ylabel="std of the centre's Z [mm]",
            title="height of the projection centre")
    ax2.set(xlabel="models from the first photo k", ylabel="std of ω [mrad]",
            title="rotation ω of the photo")
    for ax in (ax1, ax2):
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
    fig.suptitle(f"predicted std along a strip (image std {SIGMA} mm, 1:1 model scale)",
                 fontsize=10)
    fig.tight_layout()
    fig.savefig(args.output, dpi=100)


if __name__ == "__main__":
    main()
