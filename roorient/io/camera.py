"""Camera files: the calibration of one metric camera, in YAML (``docs/interior.md``).

Format::

    focal: 152.058                  # c, mm
    principal_point: [-0.001, 0.002]  # xp, yp in the fiducial system, mm
    fiducial_sigma: 0.003           # optional: sd of each calibrated coordinate, mm
    fiducials:                      # calibrated fiducial coordinates, mm
      "1": [-110.022, -0.255]
      "2": [0.256, -110.021]
      ...
    radial:                         # optional: the lens DISTORTION dr, outward positive
      k: [k0, k1, k2, k3]           #   dr = r (k0 + k1 r^2 + k2 r^4 + k3 r^6), r in mm
      # or table: [[r, dr], ...]    #   mm -> mm, piecewise linear in r through (0, 0)
    decentering: {p1: ..., p2: ...} # optional: Brown's decentering distortion; with
                                    #   p3 (mm^-2) Wolf & Dewitt's factor (1 + p3 r^2)
    refraction:                     # optional: Bertram's K, heights above the datum in m
      flying_height: 3000
      terrain_height: 500
    earth_curvature: false          # optional (default false); true needs the heights of
                                    #   'refraction', or give {flying_height, terrain_height}

The file is read with ``yaml.safe_load`` semantics (``yaml.compose`` with the safe loader,
for the line numbers); numbers are coerced here; a bad value is an ``InputError`` naming the
file, the line and the key (exit code 2).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from roorient.errors import InputError

TOP_KEYS = ("focal", "principal_point", "fiducials", "fiducial_sigma", "radial",
            "decentering", "refraction", "earth_curvature", "name")
HEIGHT_KEYS = ("flying_height", "terrain_height")


@dataclass(frozen=True)
class Camera:
    """A camera's calibration.  Lengths in mm, heights in m (above the datum)."""

    focal: float
    principal_point: tuple[float, float] = (0.0, 0.0)
    fiducials: dict[str, tuple[float, float]] = field(default_factory=dict)
    fiducial_sigma: float | None = None
    radial_k: tuple[float, float, float, float] | None = None
    radial_table: tuple[tuple[float, float], ...] | None = None
    decentering: tuple[float, ...] | None = None  # (p1, p2) or (p1, p2, p3)
    refraction: tuple[float, float] | None = None  # (flying_height, terrain_height) in m
    earth_curvature: tuple[float, float] | None = None  # (flying_height, terrain_height) in m
    name: str = "camera"
    source: str | None = None
    fiducial_lines: dict[str, int] = field(default_factory=dict)


def _line(node: Any) -> int:
    return int(node.start_mark.line) + 1


class _Reader:
    def __init__(self, label: str) -> None:
        self.label = label

    def fail(self, message: str, node: Any) -> InputError:
        return InputError(message, source=self.label, line=_line(node) if node else None)

    def number(self, node: Any, key: str, *, positive: bool = False) -> float:
        import yaml

        expected = "a positive number" if positive else "a number"
        if not isinstance(node, yaml.ScalarNode) or node.tag.endswith((":bool", ":null")):
            raise self.fail(f"'{key}' is {_show(node)}; expected {expected}", node)
        try:
            f = float(str(node.value).strip())
        except ValueError:
            raise self.fail(f"'{key}' is {node.value!r}; expected {expected}", node) from None
        if not math.isfinite(f) or (positive and f <= 0):
            raise self.fail(f"'{key}' is {node.value!r}; expected {expected}", node)
        return f

    def mapping(self, node: Any, key: str, expected: str) -> dict[str, Any]:
        import yaml

        if not isinstance(node, yaml.MappingNode):
            raise self.fail(f"'{key}' is {_show(node)}; expected {expected}", node)
        out: dict[str, Any] = {}
        for k, v in node.value:
            name = str(k.value)
            if name in out:
                raise self.fail(f"'{key}' has '{name}' twice; expected unique keys", k)
            out[name] = v
        return out

    def numbers(self, node: Any, key: str, count: int | None, expected: str) -> list[float]:
        import yaml

        if not isinstance(node, yaml.SequenceNode) or (
                count is not None and len(node.value) != count):
            raise self.fail(f"'{key}' is {_show(node)}; expected {expected}", node)
        return [self.number(v, key) for v in node.value]

    def heights(self, node: Any, key: str) -> tuple[float, float]:
        m = self.mapping(node, key, "{flying_height: H, terrain_height: h} in metres")
        for k, v in m.items():
            if k not in HEIGHT_KEYS:
                raise self.fail(f"unknown key '{k}' in {key}; expected flying_height and "
                                "terrain_height (m)", v)
        for k in HEIGHT_KEYS:
            if k not in m:
                raise self.fail(f"'{key}' has no '{k}'; expected flying_height and "
                                "terrain_height (m above the datum)", node)
        h_fly = self.number(m["flying_height"], "flying_height", positive=True)
        h_ter = self.number(m["terrain_height"], "terrain_height")
        if not h_ter < h_fly:
            raise self.fail(f"terrain_height {h_ter:g} m is not below flying_height {h_fly:g} m;"
                            " expected the camera above the terrain", m["terrain_height"])
        return h_fly, h_ter


def _show(node: Any) -> str:
    import yaml

    if isinstance(node, yaml.ScalarNode):
        return repr(node.value)
    if isinstance(node, yaml.SequenceNode):
        return f"a list of {len(node.value)}"
    return "a mapping"


def read_camera(path: str | Path) -> Camera:
    """Read and check a camera file; raises ``InputError`` naming file and line."""
    import yaml

    from roorient.io.yaml_guard import compose_file

    label = str(path)
    root = compose_file(path, "a YAML camera file")
    if root is None:
        raise InputError("the camera file is empty; expected 'focal:' and 'fiducials:'",
                         source=label)
    r = _Reader(label)
    top = r.mapping(root, "the camera file", "'key: value' lines")
    for key, node in top.items():
        if key not in TOP_KEYS:
            raise r.fail(f"unknown key '{key}'; expected one of {', '.join(TOP_KEYS)}", node)
    if "focal" not in top:
        raise r.fail("no 'focal'; expected 'focal: c' (the principal distance, mm)", root)
    focal = r.number(top["focal"], "focal", positive=True)
    pp = (0.0, 0.0)
    if "principal_point" in top:
        xp, yp = r.numbers(top["principal_point"], "principal_point", 2, "[xp, yp] in mm")
        pp = (xp, yp)
    fiducials: dict[str, tuple[float, float]] = {}
    fid_lines: dict[str, int] = {}
    if "fiducials" in top:
        for fid, node in r.mapping(top["fiducials"], "fiducials",
                                   "{id: [x, y], ...} in mm").items():
            x, y = r.numbers(node, f"fiducial {fid}", 2, "[x, y] in mm")
            fiducials[fid] = (x, y)
            fid_lines[fid] = _line(node)
    sigma = None
    if "fiducial_sigma" in top:
        sigma = r.number(top["fiducial_sigma"], "fiducial_sigma", positive=True)
    radial_k = radial_table = None
    if "radial" in top:
        rad = r.mapping(top["radial"], "radial", "'k: [k0, k1, k2, k3]' or 'table: [[r, dr], ...]'")
        if set(rad) not in ({"k"}, {"table"}):
            raise r.fail(f"'radial' has {', '.join(sorted(rad)) or 'nothing'}; expected exactly "
                         "one of 'k: [k0, k1, k2, k3]' or 'table: [[r, dr], ...]'", top["radial"])
        if "k" in rad:
            k = r.numbers(rad["k"], "k", 4, "[k0, k1, k2, k3] (dr = r (k0 + k1 r^2 + ...))")
            radial_k = (k[0], k[1], k[2], k[3])
        else:
            radial_table = _table(r, rad["table"])
    dec = None
    if "decentering" in top:
        m = r.mapping(top["decentering"], "decentering", "{p1: P1, p2: P2}")
        if set(m) not in ({"p1", "p2"}, {"p1", "p2", "p3"}):
            raise r.fail("'decentering' needs exactly p1 and p2 (and optionally p3); "
                         "expected {p1: P1, p2: P2} or {p1: P1, p2: P2, p3: P3}",
                         top["decentering"])
        dec = tuple(r.number(m[k], k) for k in ("p1", "p2", "p3") if k in m)
    refr = r.heights(top["refraction"], "refraction") if "refraction" in top else None
    curv = None
    if "earth_curvature" in top:
        node = top["earth_curvature"]
        if isinstance(node, yaml.ScalarNode) and node.tag.endswith(":bool"):
            if node.value.lower() in ("true", "yes", "on"):
                if refr is None:
                    raise r.fail("'earth_curvature: true' takes the heights of 'refraction', "
                                 "which is absent; expected {flying_height, terrain_height}",
                                 node)
                curv = refr
        else:
            curv = r.heights(node, "earth_curvature")
    name = str(top["name"].value) if "name" in top else Path(path).stem
    return Camera(focal=focal, principal_point=pp, fiducials=fiducials, fiducial_sigma=sigma,
                  radial_k=radial_k, radial_table=radial_table, decentering=dec,
                  refraction=refr, earth_curvature=curv, name=name, source=label,
                  fiducial_lines=fid_lines)


def _table(r: _Reader, node: Any) -> tuple[tuple[float, float], ...]:
    import yaml

    expected = "[[r, dr], ...] with r > 0 increasing (mm)"
    if not isinstance(node, yaml.SequenceNode) or not node.value:
        raise r.fail(f"'table' is {_show(node)}; expected {expected}", node)
    rows = []
    last = 0.0
    for item in node.value:
        rr, dr = r.numbers(item, "table", 2, expected)
        if not rr > last:
            raise r.fail(f"table radius {rr:g} after {last:g}; expected {expected}", item)
        rows.append((rr, dr))
        last = rr
    return tuple(rows)
