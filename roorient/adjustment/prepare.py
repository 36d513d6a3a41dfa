"""Preparing and checking a chunk of models for the solver, on whole arrays.

A chunk is either a columnar ``ParsedBlock`` of the fast reader or a list of
``ParsedModel`` objects; both are checked by the same vectorised rules, in this
order (the first rule a model breaks is its message):

1. the reader already failed the model (a bad row: ``ParsedModel.error``);
2. fewer than 5 points;
3. no base (from the options, the file's ``# base:`` or a base column): the
   input is unusable, ``InputError`` (exit code 2); one message names every missing
   setting (no base and no height);
4. a base that is not a positive finite length;
5. no z column and no height: ``InputError``;
6. z <= 0 at some point (the paper's z points to the nadir);
7. coordinates or weights a float cannot square (y^2/z or the weights overflow);
8. a model so small (largest |x|, |y|, z below ``MIN_SIZE`` = 1e-150) that the
   squares of its residuals underflow (m0 would be 0 and the statistics null).

A setting given but not used (a height, from --height, the environment, a config,
a manifest or ``# height:``, for a model with a z column) is no error: it becomes a
note of the model (``PreparedStack.notes``), one of its record's ``warnings``.

The models that pass are grouped by their number of points N into
``PreparedStack`` objects, ready for ``roorient.adjustment.stacked``.  Weights:
p = 1/sigma^2 from a sigma column, the weight column as it is, else 1.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from itertools import chain

import numpy as np

from roorient.adjustment.options import AdjustOptions
from roorient.adjustment.stacks import PreparedModel, PreparedStack
from roorient.errors import InputError, ModelError, RoorientError
from roorient.io.fast import ParsedBlock
from roorient.io.parallax import ParsedModel
from roorient.result import FailedModel

#: minimum number of points: five elements of relative orientation
MIN_POINTS = 5


@dataclass
class _Rows:
    """A chunk as rows: the observations of all its models one after the other."""

    names: list[str]
    sources: list[str | None]
    units: list[str]
    weightings: list[str]
    errors: list[tuple[str, int | None] | None]
    offsets: np.ndarray  # (M + 1,)
    x: np.ndarray
    y: np.ndarray
    py: np.ndarray
    z: np.ndarray | None  # NaN rows: that model has no z column
    has_z: np.ndarray  # (M,) bool
    height: np.ndarray  # (M,) NaN: none
    base: np.ndarray  # (M,) NaN: none
    meta: list[dict[str, str]]  # each model's file metadata ('# base: 90')
    p: np.ndarray
    lines: np.ndarray  # -1: no line numbers
    points: np.ndarray | None

    @property
    def counts(self) -> np.ndarray:
        return np.diff(self.offsets)


#: the smallest largest-coordinate of a model: below it the squares of residuals (about
#: 1e-3 of the size) underflow and m0 comes out as 0 (roorient is scale invariant above it)
MIN_SIZE = 1e-150


def _weights(sigma: np.ndarray | None, weight: np.ndarray | None, n: int,
             ) -> tuple[np.ndarray, str]:
    if sigma is not None:
        return 1.0 / np.asarray(sigma, float) ** 2, "sigma"
    if weight is not None:
        return np.asarray(weight, float).copy(), "weight"
    return np.ones(n), "unit"


def _none_nan(v: float | None) -> float:
    return np.nan if v is None else float(v)


def _block_rows(block: ParsedBlock) -> _Rows:
    m = len(block)
    with np.errstate(all="ignore"):
        p, weighting = _weights(block.sigma, block.weight, block.x.shape[0])
    if block.base is not None:
        base = block.base.astype(float)
    else:
        base = np.full(m, _none_nan(block.base_meta))
    rows = int(block.offsets[-1])
    return _Rows(
        names=list(block.names), sources=[block.source] * m, units=[block.unit] * m,
        weightings=[weighting] * m, errors=[None] * m, offsets=np.asarray(block.offsets),
        x=block.x, y=block.y, py=block.py, z=block.z,
        has_z=np.full(m, block.z is not None), height=np.full(m, _none_nan(block.height)),
        base=base, meta=[block.meta] * m, p=p,
        lines=block.line0 + np.arange(rows, dtype=np.int64),
        points=block.point_array(),
    )


def _model_rows(models: Sequence[ParsedModel]) -> _Rows:
    counts = np.array([m.n for m in models], dtype=np.intp)
    offsets = np.concatenate(([0], np.cumsum(counts))).astype(np.intp)
    weights = []
    with np.errstate(all="ignore"):
        for m in models:
            weights.append(_weights(m.sigma, m.weight, m.n))
    has_z = np.array([m.z is not None for m in models], dtype=bool)
    z = None
    if has_z.any():
        z = np.concatenate([np.asarray(m.z, float) if m.z is not None else np.full(m.n, np.nan)
                            for m in models]) if models else np.empty(0)

    def cat(arrays: list[np.ndarray]) -> np.ndarray:
        return np.concatenate(arrays) if arrays else np.empty(0)

    return _Rows(
        names=[m.name for m in models], sources=[m.source for m in models],
        units=[m.unit for m in models], weightings=[w for _, w in weights],
        errors=[None if m.error is None else (m.error, m.error_line) for m in models],
        offsets=offsets,
        x=cat([np.asarray(m.x, float) for m in models]),
        y=cat([np.asarray(m.y, float) for m in models]),
        py=cat([np.asarray(m.py, float) for m in models]),
        z=z, has_z=has_z,
        height=np.array([_none_nan(m.height) for m in models], dtype=float),
        base=np.array([_none_nan(m.base) for m in models], dtype=float),
        meta=[m.meta for m in models],
        p=cat([p for p, _ in weights]),
        lines=np.fromiter(chain.from_iterable(
            m.lines if len(m.lines) == m.n else [-1] * m.n for m in models),
            dtype=np.int64, count=int(offsets[-1])),
        points=np.array(list(chain.from_iterable(m.points for m in models)) + [None],
                        dtype=object)[:-1],
    )


def _meta_number(meta: dict[str, str], key: str) -> float | None:
    try:
        return float(meta[key]) if key in meta else None
    except ValueError:  # the reader already refused it where it is used
        return None


def _unused_settings(rows: _Rows, base: np.ndarray, height: np.ndarray,
                     options: AdjustOptions) -> list[tuple[str, ...]]:
    """Per model, the settings that were given but are not used (issue 12):

    * a height (--height, the environment, a config, a manifest or '# height:') for a
      model with a z column: its z values are used;
    * the file's '# base:' or '# height:' when another value is used: a base column,
      --base/--height, a manifest entry, ROORIENT_BASE or a config file overrode it.
    """
    m = len(rows.names)
    # the file's numbers, read once per metadata dict (a block's models share one)
    seen: dict[int, list[float]] = {}
    for meta in rows.meta:
        if id(meta) not in seen:
            seen[id(meta)] = [np.nan if v is None else v for v in
                              (_meta_number(meta, "base"), _meta_number(meta, "height"))]
    file_values = np.array([seen[id(meta)] for meta in rows.meta], dtype=float).reshape(m, 2)
    given_height = rows.has_z & ~np.isnan(height)
    used = np.column_stack([base, np.where(rows.has_z, np.nan, height)])
    with np.errstate(invalid="ignore"):
        overridden = (~np.isnan(file_values) & np.isfinite(used)
                      & ~np.isclose(file_values, used, rtol=1e-12))
    out: list[tuple[str, ...]] = [()] * m
    for i in np.flatnonzero(given_height | overridden.any(axis=1)).tolist():
        notes = []
        if given_height[i]:
            notes.append(f"a height of {height[i]:g} was given but is not used: the model "
                         "has a z column (a height is only for a file without z)")
        for k, key in enumerate(("base", "height")):
            if overridden[i, k]:
                if getattr(options, key) is not None:
                    where = f"--{key}"
                else:
                    where = ("a base column, " if key == "base" else "") + \
                        f"a manifest entry, ROORIENT_{key.upper()} or a config file"
                notes.append(f"the file's '# {key}: {file_values[i, k]:g}' is not used: "
                             f"{key} {used[i, k]:g} came from {where}")
        out[i] = tuple(notes)
    return out


def _first_per_model(mask: np.ndarray, row_model: np.ndarray, m: int) -> np.ndarray:
    """Index of the first row of each model where ``mask`` holds (-1: none)."""
    first = np.full(m, -1, dtype=np.intp)
    idx = np.flatnonzero(mask)
    if idx.size:
        owners, at = np.unique(row_model[idx], return_index=True)
        first[owners] = idx[at]
    return first


def check_chunk(chunk: ParsedBlock | Sequence[ParsedModel], options: AdjustOptions
                ) -> tuple[list[RoorientError | None], list[tuple[PreparedStack, np.ndarray]]]:
    """Check every model of a chunk by the rules of the module docstring.

    Returns, per model, the error it breaks (None when it passed), and the
    passing models grouped by N: ``(stack, indices of its models in the chunk)``.
    """
    rows = _block_rows(chunk) if isinstance(chunk, ParsedBlock) else _model_rows(chunk)
    m = len(rows.names)
    counts = rows.counts
    row_model = np.repeat(np.arange(m), counts)
    errors: list[RoorientError | None] = [None] * m
    failed = np.zeros(m, dtype=bool)

    def span(i: int) -> tuple[str, int | None]:
        a, b = int(rows.offsets[i]), int(rows.offsets[i + 1])
        if b > a and rows.lines[a] >= 0:
            return f" (lines {rows.lines[a]}-{rows.lines[b - 1]})", int(rows.lines[a])
        return "", None

    def fail(mask: np.ndarray, make: object) -> None:
        for i in np.flatnonzero(mask & ~failed).tolist():
            errors[i] = make(i)  # type: ignore[operator]
            failed[i] = True

    # 1. the reader's own error
    read_bad = np.array([e is not None for e in rows.errors], dtype=bool)

    def read_error(i: int) -> RoorientError:
        message, line = rows.errors[i]  # type: ignore[misc]
        return ModelError(message, model=rows.names[i], source=rows.sources[i], line=line)

    fail(read_bad, read_error)

    # 2. too few points
    def too_few(i: int) -> RoorientError:
        n = int(counts[i])
        where, first = span(i)
        return ModelError(
            f"model '{rows.names[i]}' has {n} point{'s' if n != 1 else ''}{where}; "
            "expected at least 5 to determine the five elements",
            model=rows.names[i], source=rows.sources[i], line=first,
        )

    fail(counts < MIN_POINTS, too_few)

    # 3./4. the base (a missing height is named in the same message: every missing
    # setting at once)
    base = np.full(m, float(options.base)) if options.base is not None else rows.base
    height = np.full(m, float(options.height)) if options.height is not None else rows.height
    no_height = ~rows.has_z & np.isnan(height)

    def no_base(i: int) -> RoorientError:
        if no_height[i]:
            return InputError(
                f"model '{rows.names[i]}' has no base and no height (no z column); give "
                "--base and --height, '# base: ...' and '# height: ...' lines, or base and "
                "z columns", source=rows.sources[i], line=span(i)[1],
            )
        return InputError(
            f"model '{rows.names[i]}' has no base; give --base, a '# base: ...' line or a "
            "base column", source=rows.sources[i], line=span(i)[1],
        )

    def bad_base(i: int) -> RoorientError:
        return ModelError(f"model '{rows.names[i]}': base is {base[i]:g}; expected a positive "
                          "length", model=rows.names[i], source=rows.sources[i])

    fail(np.isnan(base), no_base)  # the readers refuse NaN: NaN is 'no base given'
    with np.errstate(invalid="ignore"):
        fail(~(np.isfinite(base) & (base > 0)), bad_base)

    # 5./6. z (or the height of flat terrain)
    z_model = np.where(rows.has_z, 0.0, height)  # per model: the height where no z column
    z = np.repeat(z_model, counts)
    if rows.z is not None:
        z = np.where(np.repeat(rows.has_z, counts), rows.z, z)

    def no_z(i: int) -> RoorientError:
        return InputError(
            f"model '{rows.names[i]}' has no z column and no height; give --height, "
            "a '# height: ...' line or a z column", source=rows.sources[i], line=span(i)[1],
        )

    fail(no_height, no_z)
    notes = _unused_settings(rows, base, height, options)
    first_bad_z = _first_per_model(~(z > 0), row_model, m)

    def z_not_positive(i: int) -> RoorientError:
        r = int(first_bad_z[i])
        k = r - int(rows.offsets[i])
        src = rows.sources[i] or rows.names[i]
        line: int | None = int(rows.lines[r])
        at = ""
        if line is None or line < 0:  # no line numbers: name the point instead
            line = None
            pid = rows.points[r] if rows.points is not None else k + 1
            at = f"point {pid.decode() if isinstance(pid, bytes) else pid}: "
        return ModelError(
            f"{at}z is {z[r]:g}; expected z > 0: the paper's z points to the nadir, so points "
            "below the cameras have positive z (if your z points up, use z = -Z and y = -Y, "
            "which also changes the sign of py)",
            model=rows.names[i], source=src, line=line,
        )

    fail(first_bad_z >= 0, z_not_positive)

    # 7. magnitudes a float can square
    with np.errstate(all="ignore"):
        fine = np.isfinite(rows.y * rows.y / z) & np.isfinite(rows.p) & (rows.p != 0)
    overflow = np.zeros(m, dtype=bool)
    overflow[row_model[~fine]] = True

    def overflows(i: int) -> RoorientError:
        return ModelError(f"model '{rows.names[i]}': coordinates or weights overflow; "
                          "expected magnitudes a float can square", model=rows.names[i],
                          source=rows.sources[i])

    fail(overflow, overflows)

    # 8. lengths whose squares do not underflow (scale 1e-160: m0 = 0, statistics null)
    size = np.zeros(m)
    with np.errstate(invalid="ignore"):
        np.maximum.at(size, row_model, np.fmax(np.abs(rows.y), np.fmax(np.abs(rows.x), z)))
    tiny = (size < MIN_SIZE) & (size > 0)

    def underflows(i: int) -> RoorientError:
        return ModelError(f"model '{rows.names[i]}': its largest coordinate is {size[i]:.1e}; "
                          f"expected lengths of at least {MIN_SIZE:g} (their squares underflow "
                          "in floating point): give the coordinates in a larger unit",
                          model=rows.names[i], source=rows.sources[i], line=span(i)[1])

    fail(tiny, underflows)

    groups: list[tuple[PreparedStack, np.ndarray]] = []
    good = np.flatnonzero(~failed)
    for n in sorted(set(counts[good].tolist())):  # not np.unique: it imports numpy.ma
        sel = good[counts[good] == n]
        take = rows.offsets[sel][:, None] + np.arange(n)
        pick = sel.tolist()
        groups.append((PreparedStack(
            names=tuple(rows.names[i] for i in pick),
            sources=tuple(rows.sources[i] for i in pick),
            units=tuple(rows.units[i] for i in pick),
            weightings=tuple(rows.weightings[i] for i in pick),
            x=rows.x[take], y=rows.y[take], z=z[take], py=rows.py[take], p=rows.p[take],
            base=base[sel], points=None if rows.points is None else rows.points[take],
            lines=rows.lines[take],
            notes=tuple(notes[i] for i in pick) if any(notes[i] for i in pick) else None,
        ), sel))
    return errors, groups


def failed_record(name: str, source: str | None, n: int, exc: RoorientError) -> FailedModel:
    """The failed record of a model that broke a rule (its message names file and line)."""
    src = exc.source if exc.source is not None else source
    text = str(exc) if exc.source is not None else exc.message
    if exc.source is None and src is not None:
        text = f"{src}: {exc.message}"
    return FailedModel(name, src, n, text, exc.line)


def prepare(model: ParsedModel, options: AdjustOptions) -> PreparedModel:
    """One model checked by the same rules (a stack of one); raises the error it breaks."""
    errors, groups = check_chunk([model], options)
    if errors[0] is not None:
        raise errors[0]
    return groups[0][0].member(0)
