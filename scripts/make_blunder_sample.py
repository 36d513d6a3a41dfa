"""Write samples/blunder20.csv: samples/model20.csv with one blunder.

    python scripts/make_blunder_sample.py

The p_y reading of point P07 is made 0.050 mm too large (about 12 times its
sigma of 0.004 mm), as a mis-set measuring mark would.  Everything else,
including the truth in the metadata, is model20's.  Used by the README
section "Statistics and reliability" and by tests/test_stats_robust.py.
"""

from __future__ import annotations

from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
POINT = "P07"
BLUNDER = 0.050


def main() -> None:
    src = (ROOT / "samples" / "model20.csv").read_text(encoding="utf-8").splitlines()
    out: list[str] = []
    header: list[str] | None = None
    for line in src:
        if line.startswith("# description:"):
            out.append("# description: model20 with a blunder of +0.050 mm in the py of P07")
            out.append(f"# blunder: {POINT} py + {BLUNDER} mm")
            continue
        if line.startswith("#") or not line.strip():
            out.append(line)
            continue
        if header is None:
            header = line.split(",")
            out.append(line)
            continue
        parts = line.split(",")
        if parts[0] == POINT:
            i = header.index("py")
            parts[i] = f"{float(parts[i]) + BLUNDER:.6f}"
        out.append(",".join(parts))
    (ROOT / "samples" / "blunder20.csv").write_text("\n".join(out) + "\n", encoding="utf-8")


if __name__ == "__main__":
    main()
