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
    decentering: {p1: ..., p2: ...} # optional: Brown's decentering distortion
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
from roorient.interior.atmosphere import EARTH_RADIUS, bertram_k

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
    decentering: tuple[float, float] | None = None  # (p1, p2)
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
        if set(m) != {"p1", "p2"}:
            raise r.fail("'decentering' needs exactly p1 and p2; expected {p1: P1, p2: P2}",
                         top["decentering"])
        dec = (r.number(m["p1"], "p1"), r.number(m["p2"], "p2"))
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
    name = Path(path).stem
    if "name" in top:
        node = top["name"]
        if not isinstance(node, yaml.ScalarNode) or node.tag.endswith(":null") \
                or not str(node.value).strip():
            raise r.fail(f"'name' is {_show(node)}; expected one word or phrase (text)", node)
        name = str(node.value)
    cam = Camera(focal=focal, principal_point=pp, fiducials=fiducials, fiducial_sigma=sigma,
                 radial_k=radial_k, radial_table=radial_table, decentering=dec,
                 refraction=refr, earth_curvature=curv, name=name, source=label,
                 fiducial_lines=fid_lines)
    check_ranges(cam, r, top)
    return cam


def _table(r: _Reader, node: Any) -> tuple[tuple[float, float], ...]:
    import yaml

    expected = "[[r, dr], ...] with r > 0 increasing (mm)"
    if not isinstance(node, yaml.SequenceNode) or not node.value:
        raise r.fail(f"'table' is {_show(node)}; expected {expected}", node)
    rows: list[tuple[float, float]] = []
    last = 0.0
    for item in node.value:
        rr, dr = r.numbers(item, "table", 2, expected)
        if not rr > last:
            where = (f"starts at radius {rr:g}" if not rows else
                     f"has radius {rr:g} after radius {last:g}")
            raise r.fail(f"'table' {where}; expected {expected} (the table starts at (0, 0) "
                         "by itself)", item)
        rows.append((rr, dr))
        last = rr
    return tuple(rows)


#: the plausible ranges of a camera's values (docs/interior.md, "Plausible ranges")
FOCAL_RANGE = (1.0, 2000.0)  # mm
FIDUCIAL_LIMIT = 1000.0  # mm, |x| and |y| of a calibrated fiducial
FIDUCIAL_SIGMA_RANGE = (1e-6, 1.0)  # mm
TERRAIN_RANGE = (-500.0, 9000.0)  # m above the datum: the lowest and the highest land
FLYING_LIMIT = 50_000.0  # m above the datum: above any aircraft, within Bertram's atmosphere
#: the largest correction at the format's corner, as a fraction of its radius
MAX_CORRECTION = 0.05


def format_radius(camera: Camera) -> float:
    """The radius of the format's corner (mm) that the ranges judge the corrections at: the
    corner of the smallest rectangle about the origin that holds the fiducials (they sit
    at the middle of the sides or in the corners of the format), or c without fiducials
    (a 90-degree field of view, a wide-angle camera)."""
    big = math.hypot(max((abs(x) for x, _ in camera.fiducials.values()), default=0.0),
                     max((abs(y) for _, y in camera.fiducials.values()), default=0.0))
    return big if big > 0 else camera.focal


def check_ranges(camera: Camera, r: _Reader, top: dict[str, Any]) -> None:
    """Every value of the camera within its plausible range, or an ``InputError`` naming
    the key and its file:line.  The corrections are judged at the format's corner
    (``format_radius``): each at most ``MAX_CORRECTION`` of the radius there."""
    c = camera.focal
    if not FOCAL_RANGE[0] <= c <= FOCAL_RANGE[1]:
        slip = f" (in metres? {c:g} m is {1000 * c:g} mm)" if 1e-3 <= c < 1 else ""
        raise r.fail(f"'focal' is {c:g} mm; expected a principal distance of "
                     f"{FOCAL_RANGE[0]:g} to {FOCAL_RANGE[1]:g} mm{slip}", top["focal"])
    fids = r.mapping(top["fiducials"], "fiducials", "") if "fiducials" in top else {}
    for fid, (x, y) in camera.fiducials.items():
        if max(abs(x), abs(y)) > FIDUCIAL_LIMIT:
            raise r.fail(f"'fiducial {fid}' is at ({x:g}, {y:g}) mm; expected |x|, |y| <= "
                         f"{FIDUCIAL_LIMIT:g} mm (calibrated coordinates in mm)", fids[fid])
    big = format_radius(camera)
    where = f"at the format's corner, r = {big:.4g} mm"
    xp, yp = camera.principal_point
    if math.hypot(xp, yp) > big:
        raise r.fail(f"'principal_point' ({xp:g}, {yp:g}) mm lies outside the format "
                     f"(corner radius {big:.4g} mm); expected a point near the centre",
                     top["principal_point"])
    s = camera.fiducial_sigma
    if s is not None and not FIDUCIAL_SIGMA_RANGE[0] <= s <= FIDUCIAL_SIGMA_RANGE[1]:
        raise r.fail(f"'fiducial_sigma' is {s:g} mm; expected {FIDUCIAL_SIGMA_RANGE[0]:g} to "
                     f"{FIDUCIAL_SIGMA_RANGE[1]:g} mm", top["fiducial_sigma"])

    def too_big(part: float, key: str, node: Any, how: str) -> None:
        if not part <= MAX_CORRECTION:  # also catches an overflow to inf
            raise r.fail(f"'{key}' gives a correction of {_percent(part)} the radius "
                         f"{where}{how}; expected at most {100 * MAX_CORRECTION:g} %", node)

    if camera.radial_k is not None:
        k = camera.radial_k
        rad = _sub(top["radial"], "k")
        too_big(sum(abs(ki) * big ** (2 * i) for i, ki in enumerate(k)), "k", rad,
                " (|k0| + |k1| r^2 + |k2| r^4 + |k3| r^6)")
    if camera.radial_table is not None:
        rows = _sub(top["radial"], "table").value
        last = (0.0, 0.0)
        for (rr, dr), node in zip(camera.radial_table, rows):
            if abs(dr) > MAX_CORRECTION * rr:
                raise r.fail(f"'table' has dr = {dr:g} mm at r = {rr:g} mm, "
                             f"{_percent(abs(dr) / rr)} the radius; expected at most "
                             f"{100 * MAX_CORRECTION:g} %", node)
            prev, last = last, (rr, dr)
        if big > last[0]:  # the last segment extended to the corner
            slope = (last[1] - prev[1]) / (last[0] - prev[0])
            too_big(abs(slope), "table", rows[-1],
                    f" (its last segment extended, slope {slope:.3g})")
    if camera.decentering is not None:
        p1, p2 = camera.decentering
        dec = top["decentering"]
        too_big(max(3 * abs(p1) + abs(p2), abs(p1) + 3 * abs(p2)) * big,
                "p1" if abs(p1) >= abs(p2) else "p2",
                _sub(dec, "p1" if abs(p1) >= abs(p2) else "p2"), " (up to (3|p1| + |p2|) r^2)")
    for key, heights in (("refraction", camera.refraction),
                         ("earth_curvature", camera.earth_curvature)):
        if heights is None:
            continue
        node = top[key] if isinstance(top[key].value, list) else top["refraction"]
        h_fly, h_ter = heights
        if not TERRAIN_RANGE[0] <= h_ter <= TERRAIN_RANGE[1]:
            raise r.fail(f"'terrain_height' is {h_ter:g} m; expected {TERRAIN_RANGE[0]:g} to "
                         f"{TERRAIN_RANGE[1]:g} m above the datum (the lowest and the highest "
                         "land)", _sub(node, "terrain_height"))
        if not h_fly <= FLYING_LIMIT:
            raise r.fail(f"'flying_height' is {h_fly:g} m; expected at most {FLYING_LIMIT:g} m "
                         "above the datum (an aircraft in the atmosphere of Bertram's "
                         "refraction model)", _sub(node, "flying_height"))
        ratio = (big / c) ** 2
        if key == "refraction":
            part = abs(bertram_k(h_fly, h_ter)) * (1.0 + ratio)
        else:
            part = (h_fly - h_ter) * big * big / (2.0 * EARTH_RADIUS * c * c)
        too_big(part, key, node, f" with c = {c:g} mm")


def _percent(part: float) -> str:
    if not math.isfinite(part):
        return "more than 1e308 times"
    return f"{part:.3g} times" if part >= 10 else f"{100 * part:.3g} % of"


def _sub(node: Any, key: str) -> Any:
    """The value node of ``key`` in a mapping node (the node itself when absent)."""
    for k, v in getattr(node, "value", []) if isinstance(getattr(node, "value", None),
                                                          list) else []:
        if getattr(k, "value", None) == key:
            return v
    return node
