"""Reading layout files for ``roorient design FILE``: planned points, no parallaxes.

Format: as a parallax file (``roorient.io.parallax``) without py, read by the one table
reader (``roorient.io.table``, the ``LAYOUT`` kind of ``roorient.io.kinds``):
``# base: ...``, ``# height: ...``, ``# unit: ...`` metadata lines, a header with
``point`` (optional; ``pt``, ``id`` ... as in parallax files), ``x``, ``y`` and ``z``
(or a height).  The columns of a parallax file (py, sigma, weight, model, base) are
skipped, so a parallax file is also a layout.  Every problem, a bad row included,
raises ``InputError`` naming the file and line (exit code 2): a layout is one group.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from roorient.design.layouts import Layout
from roorient.errors import InputError
from roorient.io import table
from roorient.io.kinds import LAYOUT


def read_layout(
    path: str | Path,
    *,
    base: float | None = None,
    height: float | None = None,
    warnings: list[str] | None = None,
) -> Layout:
    """A layout CSV: columns point (optional), x, y, z (or ``height``), no py.

    ``base``/``height`` arguments override the metadata lines.  Unknown columns are
    reported in ``warnings`` when a list is given.
    """
    sink = warnings if warnings is not None else []
    stream, label, owned = table.open_source(path)
    try:
        lines = table.Lines.of_stream(stream, label)
        it = iter(lines)
        try:
            pre = table.read_preamble(it)
            header = table.resolve_header(LAYOUT, pre, label, sink)
            header.require()
            b = base if base is not None else table.meta_float(pre, "base", label)
            h = height if height is not None else table.meta_float(pre, "height", label)
            no_z = "z" not in header.index and h is None
            if b is None and no_z:  # every missing setting in one message
                raise InputError("no base and no height (no z column); give --base and "
                                 "--height, or '# base: ...' and '# height: ...' lines",
                                 source=label, line=header.line)
            if b is None:
                raise InputError("no base; give --base or a '# base: ...' line", source=label)
            if not b > 0:
                raise InputError(f"base is {b:g}; expected a positive length", source=label)
            if no_z:
                raise InputError("no z column and no height; give --height or a "
                                 "'# height: ...' line", source=label, line=header.line)
            for key, given, value in (("base", base, b), ("height", height, h)):
                meta = table.meta_float(pre, key, label)
                if given is not None and meta is not None and meta != given and (
                        key == "base" or "z" not in header.index):
                    sink.append(f"{label}: the file's '# {key}: {meta:g}' is not used: "
                                f"{key} {value:g} was given (--{key}, ROORIENT_"
                                f"{key.upper()} or a config file)")
            if "z" in header.index and h is not None:  # given but not used (issue 12)
                sink.append(f"{label}: a height of {h:g} was given but is not used: the "
                            "layout has a z column (a height is only for a file without z)")
            groups = list(table.read_groups(header, it, Path(label).stem))
        finally:
            sink.extend(lines.warnings)
    finally:
        if owned:
            stream.close()
    g = groups[0]  # no group column: one group
    checked = table.check_group(header, g, lambda _name: "")
    error, line, column = checked.error, checked.error_line, checked.error_column
    cols = checked.columns
    if error is None and "z" not in cols:
        cols["z"] = np.full(len(g.rows), float(h))  # type: ignore[arg-type]
        i = table.first_not_positive(cols["z"])
        if i is not None:
            error, line = f"z is {cols['z'][i]:g}; {LAYOUT.by_name['z'].positive}", g.lines[i]
    if error is not None:
        raise InputError(error, source=label, line=line, column=column)
    x, y, z = (np.ascontiguousarray(cols[c]) for c in ("x", "y", "z"))
    for a in (x, y, z):
        a.setflags(write=False)
    return Layout(Path(label).stem, x, y, z, float(b), tuple(g.points),
                  {"kind": "file", "b": float(b)}, pre.meta.get("unit", "unspecified"), label)
