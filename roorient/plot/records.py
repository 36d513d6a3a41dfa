"""What the pictures of the orient, interior, absolute and bundle records show, as plain
numpy (no matplotlib here; ``roorient.plot.vectors`` draws them).

Each record becomes one or more ``RecordView``: a title and a few panels, each panel a
plane (image, fiducial or ground coordinates) with sets of points and sets of residual
vectors, or a bar chart of one residual per point (the height residuals).

* orient (roorient/orient/1): both photos.  The image points are the model points
  projected back into each photo (``roorient.collinearity``: the left photo at the
  origin with M = I, the right one at (bx, by, bz) with M(omega, phi, kappa)); the
  collinearity criterion's residuals (vx, vy of each photo) are drawn on both; the
  other criteria leave a y-parallax p_y at every model point, drawn on the right photo
  as the correction to y″ that removes it, p_y c / (−Z) (p_y = −(Y″ − Y′) at model
  scale, c / (−Z) the point's image scale).  The points of the left photo are coloured
  by the model point's σZ.
* interior (roorient/interior/1): one view per photo; the calibrated fiducials with
  their residuals v = fitted − calibrated, on the format (the square through the
  outermost fiducial).
* absolute (roorient/absolute/1): the ground plan of the model points, the control's
  plan residuals (v = transformed − known) and the check points' (e), and the height
  residuals vz / ez as bars.
* bundle (roorient/bundle/1): the photos' centres, the points coloured by σZ, control
  and check points; the control's residual vectors (vX, vY) and the check points'
  differences (dX, dY).

Image axes: x to the right, y up (the photo as seen from its back, looking down);
ground axes: X east to the right, Y north up (ENU, the control's axes).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from roorient.errors import InputError

ORIENT = "roorient/orient/1"
INTERIOR = "roorient/interior/1"
ABSOLUTE = "roorient/absolute/1"
BUNDLE = "roorient/bundle/1"
SCHEMAS = (ORIENT, INTERIOR, ABSOLUTE, BUNDLE)


@dataclass(frozen=True)
class PointSet:
    """Points of one kind: positions, ids (labelled when ``labelled``), a marker."""

    label: str
    x: np.ndarray
    y: np.ndarray
    ids: tuple[str, ...]
    marker: str = "o"
    labelled: bool = True
    values: np.ndarray | None = None  # a colour per point (e.g. σZ), with value_label
    value_label: str = ""
    gid: str = "points"


@dataclass(frozen=True)
class VectorSet:
    """Residual vectors (u, v) at (x, y), in ``unit`` (the key's unit)."""

    label: str
    x: np.ndarray
    y: np.ndarray
    u: np.ndarray
    v: np.ndarray
    ids: tuple[str, ...]
    unit: str
    plot_unit: str  # the unit of the plane the vectors are drawn on (x, y)
    gid: str = "vectors"


@dataclass(frozen=True)
class Bars:
    """One residual per point (the height residuals), in ``unit``."""

    label: str
    ids: tuple[str, ...]
    values: np.ndarray
    unit: str
    gid: str = "bars"


@dataclass(frozen=True)
class Panel:
    title: str
    xlabel: str
    ylabel: str
    points: tuple[PointSet, ...] = ()
    vectors: tuple[VectorSet, ...] = ()
    bars: tuple[Bars, ...] = ()
    frame: tuple[float, float, float, float] | None = None  # xmin, xmax, ymin, ymax
    centre_mark: bool = False  # the principal point at (0, 0)


@dataclass(frozen=True)
class RecordView:
    name: str
    title: str
    subtitle: str
    panels: tuple[Panel, ...] = field(default_factory=tuple)


def _arr(rows: Sequence[Mapping[str, Any]], key: str) -> np.ndarray:
    return np.array([np.nan if r.get(key) is None else float(r[key]) for r in rows])


def _number(value: Any, where: str, source: str | None, line: int | None) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not np.isfinite(value):
        raise InputError(f"{where} is {value!r}; expected a number", source=source, line=line)
    return float(value)


def _rows(doc: Mapping[str, Any], key: str, need: Sequence[str], source: str | None,
          line: int | None) -> list[Mapping[str, Any]]:
    rows = doc.get(key)
    if not isinstance(rows, list) or not all(isinstance(r, dict) for r in rows):
        raise InputError(f"{key} is not a list of rows; expected a {doc.get('schema')} "
                         "record as roorient writes it", source=source, line=line)
    for i, r in enumerate(rows):
        for k in need:
            if k not in r:
                raise InputError(f"{key}[{i}] has no {k!r}", source=source, line=line)
    return rows


def _dict(doc: Mapping[str, Any], key: str) -> Mapping[str, Any]:
    value = doc.get(key)
    return value if isinstance(value, dict) else {}


def _list(doc: Mapping[str, Any], key: str) -> list[Any]:
    value = doc.get(key)
    return value if isinstance(value, list) else []


def _m0_text(doc: Mapping[str, Any]) -> str:
    m0 = doc.get("m0")
    return "m0 = —" if not isinstance(m0, (int, float)) else f"m0 = {m0:.4g}"


# ------------------------------------------------------------------ orient

def orient_view(doc: Mapping[str, Any], *, source: str | None = None,
                line: int | None = None) -> RecordView:
    """Both photos of an orient record with their image residual vectors."""
    from roorient.collinearity import image_coordinates
    from roorient.rotation import rotation_matrix
    from roorient.units import angle_factor

    if doc.get("status") != "ok":
        raise InputError(f"the pair failed ({doc.get('error')}): nothing to draw",
                         source=source, line=line)
    pts = _rows(doc, "points", ("point", "X", "Y", "Z"), source, line)
    units = _dict(doc, "units")
    unit = str(units.get("image", "mm"))
    f = angle_factor(str(units.get("angle", "rad")))
    els = _dict(doc, "elements")
    val = {k: _number((els.get(k) or {}).get("value"), f"elements.{k}.value", source, line)
           for k in ("by", "bz", "omega", "phi", "kappa")}
    c = _number(doc.get("focal"), "focal", source, line)
    bx = _number(doc.get("bx"), "bx", source, line)
    xyz = np.column_stack([_arr(pts, k) for k in ("X", "Y", "Z")])
    ids = tuple(str(r["point"]) for r in pts)
    m2 = rotation_matrix(val["omega"] / f, val["phi"] / f, val["kappa"] / f)
    left, _ = image_coordinates(xyz, c)
    right, _ = image_coordinates((xyz - np.array([bx, val["by"], val["bz"]])) @ m2.T, c)
    s_z = _arr(pts, "sZ") if all("sZ" in r for r in pts) else None
    ru, fac = ("µm", 1e-3) if unit == "mm" else (unit, 1.0)  # vectors in µm on mm
    crit = str(doc.get("criterion", "parallax"))
    vec_l: tuple[VectorSet, ...] = ()
    if crit == "collinearity" and all("vx1" in r for r in pts):
        vec_l = (VectorSet("image residuals v (computed − observed)", left[:, 0], left[:, 1],
                           _arr(pts, "vx1") / fac, _arr(pts, "vy1") / fac, ids, ru, unit,
                           gid="vectors:left"),)
        vec_r = VectorSet("image residuals v (computed − observed)", right[:, 0],
                          right[:, 1], _arr(pts, "vx2") / fac, _arr(pts, "vy2") / fac, ids,
                          ru, unit, gid="vectors:right")
    else:
        py = _arr(pts, "py")
        scale = c / -xyz[:, 2]
        vec_r = VectorSet("y-parallax left, as the correction to y″ (p_y c/−Z)",
                          right[:, 0], right[:, 1], np.zeros(len(ids)), py * scale / fac,
                          ids, ru, unit, gid="vectors:right")
    sz_label = f"σZ of the model point [{unit}]"
    lp = PointSet("image points (the model points projected)", left[:, 0], left[:, 1], ids,
                  values=s_z, value_label=sz_label, gid="points:left")
    rp = PointSet("image points (the model points projected)", right[:, 0], right[:, 1], ids,
                  gid="points:right")
    xl, yl = f"x′ [{unit}]", f"y′ [{unit}]"
    panels = (Panel("left photo ′ (σZ of each model point)", xl, yl, (lp,), vec_l,
                    centre_mark=True),
              Panel("right photo ″ (residual vectors)", "x″" + xl[2:], "y″" + yl[2:], (rp,),
                    (vec_r,), centre_mark=True))
    name = str(doc.get("model") or "pair")
    m0_unit = str(units.get("m0", ""))
    m0_unit = " (ratio to σ)" if m0_unit.startswith("1") else f" {m0_unit}".rstrip()
    sub = f"{crit} criterion, N = {len(ids)}, {_m0_text(doc)}{m0_unit}, c = {c:g} {unit}"
    return RecordView(name, f"orient: pair {name}", sub, panels)


# ---------------------------------------------------------------- interior

def interior_views(doc: Mapping[str, Any], *, source: str | None = None,
                   line: int | None = None) -> list[RecordView]:
    """One view per photo of an interior record: the fiducial residuals on the format."""
    photos = doc.get("photos")
    if not isinstance(photos, list):
        photos = [doc]
    out = []
    for ph in photos:
        if not isinstance(ph, dict) or ph.get("status") != "ok":
            continue
        res = _rows(ph, "residuals", ("fiducial", "x", "y", "vx", "vy"), source, line)
        x, y = _arr(res, "x"), _arr(res, "y")
        ids = tuple(str(r["fiducial"]) for r in res)
        half = float(np.nanmax(np.maximum(np.abs(x), np.abs(y)))) if len(res) else 1.0
        outl = [bool(r.get("outlier")) for r in res]
        sets = [PointSet("calibrated fiducials", x, y, ids, marker="+", gid="fiducials")]
        if any(outl):
            k = np.array(outl)
            sets.append(PointSet("outliers", x[k], y[k], tuple(np.array(ids)[k]), marker="O",
                                 labelled=False, gid="outliers"))
        vec = VectorSet("residuals v = fitted − calibrated", x, y, _arr(res, "vx") * 1e3,
                        _arr(res, "vy") * 1e3, ids, "µm", "mm", gid="vectors")
        s0 = ph.get("s0")
        s0t = "—" if not isinstance(s0, (int, float)) else f"{s0 * 1e3:.3g} µm"
        photo = str(ph.get("photo"))
        panel = Panel(f"photo {photo}: fiducial residuals on the format", "x [mm]",
                      "y [mm]", tuple(sets), (vec,), frame=(-half, half, -half, half),
                      centre_mark=True)
        out.append(RecordView(photo, f"interior: photo {photo}",
                              f"{ph.get('transform')} transform, {len(res)} fiducials, "
                              f"s0 = {s0t}", (panel,)))
    if not out:
        raise InputError("no photo of this interior record was oriented: nothing to draw",
                         source=source, line=line)
    return out


# ---------------------------------------------------------------- absolute

def _plan_label(units: Mapping[str, Any]) -> tuple[str, str, str]:
    u = str(units.get("length", "m"))
    return u, f"X [{u}] (east)", f"Y [{u}] (north)"


def absolute_view(doc: Mapping[str, Any], *, source: str | None = None,
                  line: int | None = None) -> RecordView:
    """The model on the ground: control and check points with their plan residual vectors,
    the height residuals as bars."""
    if doc.get("status", "ok") != "ok":
        raise InputError("the absolute orientation failed: nothing to draw", source=source,
                         line=line)
    pts = _rows(doc, "points", ("point", "X", "Y"), source, line)
    ctl = _rows(doc, "control", ("point", "vx", "vy", "vz"), source, line)
    chk = _rows(doc, "check", ("point", "ex", "ey", "ez"), source, line) \
        if doc.get("check") else []
    units = _dict(doc, "units")
    u, xl, yl = _plan_label(units)
    where = {str(p["point"]): (float(p["X"]), float(p["Y"])) for p in pts}
    ctl = [r for r in ctl if str(r["point"]) in where]
    chk = [r for r in chk if str(r["point"]) in where]

    def at(rows: Sequence[Mapping[str, Any]]) -> tuple[np.ndarray, np.ndarray, tuple[str, ...]]:
        ids = tuple(str(r["point"]) for r in rows)
        xy = np.array([where[i] for i in ids]).reshape(-1, 2)
        return xy[:, 0], xy[:, 1], ids

    others = [p for p in pts if str(p["point"]) not in {str(r["point"]) for r in (*ctl, *chk)}]
    sets = []
    if others:
        ox, oy, oid = at(others)
        sets.append(PointSet("model points", ox, oy, oid, marker=".", labelled=False,
                             gid="points:model"))
    cx, cy, cid = at(ctl)
    sets.append(PointSet("control points", cx, cy, cid, marker="^", gid="points:control"))
    vecs = [VectorSet("control residuals v = transformed − known", cx, cy,
                      np.nan_to_num(_arr(ctl, "vx")), np.nan_to_num(_arr(ctl, "vy")), cid,
                      u, u, gid="vectors:control")]
    bars = [Bars("control: vz", cid, _arr(ctl, "vz"), u, gid="bars:control")]
    if chk:
        kx, ky, kid = at(chk)
        sets.append(PointSet("check points", kx, ky, kid, marker="s", gid="points:check"))
        vecs.append(VectorSet("check differences e = transformed − known", kx, ky,
                              _arr(chk, "ex"), _arr(chk, "ey"), kid, u, u,
                              gid="vectors:check"))
        bars.append(Bars("check: ez", kid, _arr(chk, "ez"), u, gid="bars:check"))
    stats = _dict(doc, "statistics")
    outl = [o for o in stats.get("outliers") or [] if isinstance(o, dict)
            and str(o.get("point")) in where]
    if outl:
        ox, oy, oid = at(outl)
        sets.append(PointSet("outliers (the statistics' test)", ox, oy, oid, marker="O",
                             labelled=False, gid="outliers"))
    plan = Panel("plan: residual vectors", xl, yl, tuple(sets), tuple(vecs))
    height = Panel("height residuals", "point", f"vz, ez [{u}]", bars=tuple(bars))
    name = str(doc.get("model") or "model")
    sub = (f"{len(ctl)} control, {len(chk)} check points, {_m0_text(doc)}, "
           f"scale {_number(_dict(doc, 'scale').get('value'), 'scale', source, line):.6g}")
    ctl_src = str(doc.get("control_source") or "the control").replace("\\", "/")
    return RecordView(name, f"absolute: {name} on {ctl_src.rsplit('/', 1)[-1]}",
                      sub, (plan, height))


# ------------------------------------------------------------------ bundle

def bundle_view(doc: Mapping[str, Any], *, source: str | None = None,
                line: int | None = None) -> RecordView:
    """The block in plan: photo centres, points coloured by σZ, control and check points
    with the control's residual vectors and the check points' differences."""
    if doc.get("status") != "ok":
        raise InputError(f"the bundle failed ({doc.get('error')}): nothing to draw",
                         source=source, line=line)
    photos = _rows(doc, "photos", ("photo", "X", "Y"), source, line)
    pts = _rows(doc, "points", ("point", "X", "Y"), source, line)
    units = _dict(doc, "units")
    u, xl, yl = _plan_label(units)
    roles = {str(p["point"]): str(p.get("role") or "tie") for p in pts}
    xy = {str(p["point"]): (float(p["X"]), float(p["Y"])) for p in pts}
    tie = [p for p in pts if roles[str(p["point"])] not in ("control", "check")]
    s_z = _arr(tie, "sZ") if tie and all("sZ" in p for p in tie) else None
    sets = [PointSet("tie points (colour: σZ)", _arr(tie, "X"), _arr(tie, "Y"),
                     tuple(str(p["point"]) for p in tie), marker=".", labelled=False,
                     values=s_z, value_label=f"σZ [{u}]", gid="points:tie"),
            PointSet("photo centres", _arr(photos, "X"), _arr(photos, "Y"),
                     tuple(str(p["photo"]) for p in photos), marker="P", gid="centres")]
    vecs = []
    ctl_rows = _list(doc, "control")
    v: dict[str, dict[str, float]] = {}
    for r in ctl_rows:
        if isinstance(r, dict) and str(r.get("point")) in xy and r.get("v") is not None:
            v.setdefault(str(r["point"]), {})[str(r.get("coordinate"))] = float(r["v"])
    ctl_ids = tuple(i for i in xy if roles[i] == "control")
    if ctl_ids:
        cx = np.array([xy[i][0] for i in ctl_ids])
        cy = np.array([xy[i][1] for i in ctl_ids])
        sets.append(PointSet("control points", cx, cy, ctl_ids, marker="^",
                             gid="points:control"))
        vecs.append(VectorSet("control residuals v (vX, vY)", cx, cy,
                              np.array([v.get(i, {}).get("X", 0.0) for i in ctl_ids]),
                              np.array([v.get(i, {}).get("Y", 0.0) for i in ctl_ids]),
                              ctl_ids, u, u, gid="vectors:control"))
    check = _dict(doc, "check")
    chk = [r for r in check.get("points") or [] if isinstance(r, dict)
           and str(r.get("point")) in xy]
    if chk:
        kid = tuple(str(r["point"]) for r in chk)
        kx = np.array([xy[i][0] for i in kid])
        ky = np.array([xy[i][1] for i in kid])
        sets.append(PointSet("check points", kx, ky, kid, marker="s", gid="points:check"))
        vecs.append(VectorSet("check differences (dX, dY) = adjusted − known", kx, ky,
                              _arr(chk, "dX"), _arr(chk, "dY"), kid, u, u,
                              gid="vectors:check"))
    name = str(doc.get("source") or "block").replace("\\", "/").rsplit("/", 1)[-1]
    sub = (f"{len(photos)} photos, {len(pts)} points, {_m0_text(_dict(doc, 'statistics'))}; "
           f"datum: {_dict(doc, 'datum').get('kind', '?')}")
    panel = Panel("plan of the block", xl, yl, tuple(sets), tuple(vecs))
    return RecordView("block", f"bundle: {name}", sub, (panel,))


def views_of(doc: Mapping[str, Any], *, source: str | None = None,
             line: int | None = None) -> list[RecordView]:
    """The views of one record of the kinds above (by its schema)."""
    schema = doc.get("schema")
    if schema == ORIENT:
        return [orient_view(doc, source=source, line=line)]
    if schema == INTERIOR:
        return interior_views(doc, source=source, line=line)
    if schema == ABSOLUTE:
        return [absolute_view(doc, source=source, line=line)]
    if schema == BUNDLE:
        return [bundle_view(doc, source=source, line=line)]
    raise InputError(f"schema is {schema!r}; expected one of {', '.join(SCHEMAS)}",
                     source=source, line=line)
