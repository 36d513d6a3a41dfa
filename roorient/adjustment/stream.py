"""The plain library API: ``adjust`` for one model, ``adjust_many`` for a stream.

Both use the same stacked solver: ``adjust_many`` collects models in chunks,
groups them by the number of points, and solves each group as one stack.
"""

from __future__ import annotations

from collections.abc import Iterable, Iterator, Sequence
from dataclasses import dataclass

import numpy as np

from roorient.errors import GeometryError, InputError, ModelError
from roorient.io.parallax import ParsedModel
from roorient.model import (
    base_centre,
    design_matrix,
    diagonal_centre,
    reference_scale,
    to_base_matrix,
)
from roorient.result import AdjustmentResult, FailedModel
from roorient.solve import COND_LIMIT, solve_stack
from roorient.stats import ALPHA, ALPHA0, BETA, Levels, split, stack_stats

CentreSpec = str | tuple[float, float, float]


@dataclass(frozen=True)
class AdjustOptions:
    """How to adjust.  ``base``/``height`` override what a file carries."""

    base: float | None = None
    height: float | None = None
    centre: CentreSpec = "diagonal"
    sigma0: float | None = None
    method: str = "auto"
    cond_limit: float = COND_LIMIT
    alpha: float = ALPHA  # global test
    alpha0: float = ALPHA0  # single-observation tests
    beta: float = BETA  # power of the MDB
    snoop: bool = False  # iterative data snooping (roorient.adjustment.robust)
    robust: str | None = None  # IRLS weight function: huber, danish, igg3

    @property
    def levels(self) -> Levels:
        return Levels(alpha=self.alpha, alpha0=self.alpha0, beta=self.beta)


@dataclass(frozen=True)
class Prepared:
    """A model ready for the solver: arrays, weights, base, centre."""

    name: str
    source: str | None
    points: tuple[str, ...]
    lines: tuple[int, ...]
    x: np.ndarray
    y: np.ndarray
    z: np.ndarray
    py: np.ndarray
    p: np.ndarray
    weighting: str
    base: float
    unit: str


def _where(model: ParsedModel, i: int) -> str:
    src = model.source or model.name
    if model.lines:
        return f"{src}:{model.lines[i]}"
    return f"{src}: point {model.points[i] if model.points else i + 1}"


def prepare(model: ParsedModel, options: AdjustOptions) -> Prepared:
    """Check one parsed model and turn it into solver input; raises ModelError."""
    if model.error is not None:
        raise ModelError(model.error, model=model.name, source=model.source, line=model.error_line)
    n = model.n
    if n < 5:
        where = f" (lines {model.lines[0]}-{model.lines[-1]})" if model.lines else ""
        raise ModelError(
            f"model '{model.name}' has {n} point{'s' if n != 1 else ''}{where}; "
            "expected at least 5 to determine the five elements",
            model=model.name, source=model.source,
            line=model.lines[0] if model.lines else None,
        )
    base = options.base if options.base is not None else model.base
    if base is None:
        raise InputError(
            f"model '{model.name}' has no base; give --base, a '# base: ...' line or a base column",
            source=model.source, line=model.lines[0] if model.lines else None,
        )
    if not np.isfinite(base) or base <= 0:
        raise ModelError(f"model '{model.name}': base is {base:g}; expected a positive length",
                         model=model.name, source=model.source)
    height = options.height if options.height is not None else model.height
    if model.z is not None:
        z = np.asarray(model.z, dtype=float)
    elif height is not None:
        z = np.full(n, float(height))
    else:
        raise InputError(
            f"model '{model.name}' has no z column and no height; give --height, "
            "a '# height: ...' line or a z column",
            source=model.source, line=model.lines[0] if model.lines else None,
        )
    bad = np.flatnonzero(~(z > 0))
    if bad.size:
        i = int(bad[0])
        raise ModelError(
            f"z is {z[i]:g}; expected z > 0: the paper's z points to the nadir, so points "
            "below the cameras have positive z (if your z points up, use z = -Z and y = -Y, "
            "which also changes the sign of py)",
            model=model.name, source=_where(model, i),
        )
    if model.sigma is not None:
        p = 1.0 / np.asarray(model.sigma, float) ** 2
        weighting = "sigma"
    elif model.weight is not None:
        p = np.asarray(model.weight, float).copy()
        weighting = "weight"
    else:
        p = np.ones(n)
        weighting = "unit"
    x = np.asarray(model.x, float)
    y = np.asarray(model.y, float)
    py = np.asarray(model.py, float)
    with np.errstate(all="ignore"):
        scale_ok = np.all(np.isfinite(y * y / z)) and np.all(np.isfinite(p))
    if not scale_ok or np.any(p == 0):
        raise ModelError(f"model '{model.name}': coordinates or weights overflow; "
                         "expected magnitudes a float can square", model=model.name,
                         source=model.source)
    return Prepared(model.name, model.source, model.points, model.lines, x, y, z, py, p,
                    weighting, float(base), model.unit)


def _centres(group: Sequence[Prepared], spec: CentreSpec) -> tuple[np.ndarray, str]:
    if isinstance(spec, tuple):
        return np.tile(np.asarray(spec, float), (len(group), 1)), "explicit"
    if spec == "base":
        return base_centre(np.array([g.base for g in group])), "base"
    if spec == "diagonal":
        x = np.stack([g.x for g in group])
        y = np.stack([g.y for g in group])
        z = np.stack([g.z for g in group])
        p = np.stack([g.p for g in group])
        return diagonal_centre(x, y, z, p), "diagonal"
    raise ValueError(f"unknown centre {spec!r}; expected 'diagonal', 'base' or (x_d, y_d, z_d)")


def solve_group(
    group: Sequence[Prepared], options: AdjustOptions
) -> list[AdjustmentResult | FailedModel]:
    """Adjust models of equal N as one stack."""
    x = np.stack([g.x for g in group])
    y = np.stack([g.y for g in group])
    z = np.stack([g.z for g in group])
    py = np.stack([g.py for g in group])
    p = np.stack([g.p for g in group])
    base = np.array([g.base for g in group])
    centre, mode = _centres(group, options.centre)
    a = design_matrix(x, y, z, centre)
    sol = solve_stack(a, py, p, method=options.method, cond_limit=options.cond_limit,
                      reference=reference_scale(x, y, z, p))
    t = to_base_matrix(centre, base)
    bx = np.einsum("mij,mj->mi", t, sol.x)
    bq = t @ sol.Q @ np.swapaxes(t, -1, -2)
    n = x.shape[1]
    f = n - 5
    levels = options.levels
    st = stack_stats(a, p, sol.v, sol.Q, sol.vtpv, f, base_t=t,
                     sigma0_prior=options.sigma0, levels=levels)
    out: list[AdjustmentResult | FailedModel] = []
    for i, g in enumerate(group):
        if sol.singular[i]:
            from roorient.adjustment.explain import explain_singular  # only for failures

            msg = explain_singular(g.x, g.y, g.z, g.p, centre[i], float(sol.cond[i]))
            span = f" (lines {g.lines[0]}-{g.lines[-1]})" if g.lines else ""
            out.append(FailedModel(g.name, g.source, n, f"model '{g.name}'{span}: {msg}",
                                   g.lines[0] if g.lines else None))
            continue
        m0 = float(np.sqrt(sol.vtpv[i] / f)) if f > 0 else None
        if options.sigma0 is not None:
            sigma0, source = float(options.sigma0), "a priori"
        elif m0 is not None:
            sigma0, source = m0, "a posteriori"
        else:
            sigma0, source = None, None
        warnings: tuple[str, ...] = ()
        if f == 0:
            warnings = ("N = 5: exact solution, no redundancy; m0 is not defined",)
        elif f <= 2 and options.sigma0 is not None:
            warnings = (f"f = {f}: the global test has little power with so few "
                        "redundant observations",)
        obs, gtest = split(st, i, levels, f)
        xi, qi, bxi, bqi, vi, pi = (sol.x[i], sol.Q[i], bx[i], bq[i], sol.v[i], g.p)
        for arr in (xi, qi, bxi, bqi, vi, pi):
            arr.setflags(write=False)
        out.append(
            AdjustmentResult(
                model=g.name, source=g.source, n=n, redundancy=f, base=g.base,
                centre=(float(centre[i, 0]), float(centre[i, 1]), float(centre[i, 2])),
                centre_mode=mode, x=xi, Q=qi, base_x=bxi, base_Q=bqi,
                m0=m0, sigma0=sigma0, sigma0_source=source, points=g.points, v=vi,
                weights=pi, weighting=g.weighting, condition=float(sol.cond[i]),
                length_unit=g.unit, warnings=warnings, lines=g.lines,
                obs_stats=obs, global_test=gtest,
            )
        )
    return out


def adjust_many(
    models: Iterable[ParsedModel],
    options: AdjustOptions | None = None,
    *,
    chunk: int = 4096,
) -> Iterator[AdjustmentResult | FailedModel]:
    """Adjust a stream of models, in input order, stacking up to ``chunk`` at a time.

    A model that cannot be adjusted yields a ``FailedModel``; the stream goes on.
    ``InputError`` (a whole input unusable) propagates.
    """
    opts = options or AdjustOptions()
    buffer: list[ParsedModel] = []
    for model in models:
        buffer.append(model)
        if len(buffer) >= chunk:
            yield from _adjust_chunk(buffer, opts)
            buffer = []
    if buffer:
        yield from _adjust_chunk(buffer, opts)


def _adjust_chunk(
    models: list[ParsedModel], opts: AdjustOptions
) -> list[AdjustmentResult | FailedModel]:
    results: list[AdjustmentResult | FailedModel | None] = [None] * len(models)
    groups: dict[int, list[tuple[int, Prepared]]] = {}
    for i, m in enumerate(models):
        try:
            prep = prepare(m, opts)
        except ModelError as exc:
            src = exc.source if exc.source is not None else m.source
            text = str(exc) if exc.source is not None else exc.message
            if exc.source is None and src is not None:
                text = f"{src}: {exc.message}"
            results[i] = FailedModel(m.name, src, m.n, text, exc.line)
            continue
        groups.setdefault(prep.py.shape[0], []).append((i, prep))
    solver = solve_group
    if opts.snoop or opts.robust:
        from roorient.adjustment import robust

        solver = robust.solve_group_robust
    for items in groups.values():
        solved = solver([p for _, p in items], opts)
        for (i, _), r in zip(items, solved):
            if isinstance(r, FailedModel) and r.source:
                where = r.source if r.line is None else f"{r.source}:{r.line}"
                r = FailedModel(r.model, r.source, r.n, f"{where}: {r.error}", r.line)
            results[i] = r
    return [r for r in results if r is not None]


def adjust(
    model: ParsedModel | np.ndarray | Sequence[float],
    y: np.ndarray | Sequence[float] | None = None,
    z: np.ndarray | Sequence[float] | float | None = None,
    py: np.ndarray | Sequence[float] | None = None,
    *,
    base: float | None = None,
    height: float | None = None,
    sigma: np.ndarray | Sequence[float] | None = None,
    weight: np.ndarray | Sequence[float] | None = None,
    points: Sequence[str] | None = None,
    name: str = "model",
    centre: CentreSpec = "diagonal",
    sigma0: float | None = None,
    method: str = "auto",
) -> AdjustmentResult:
    """Adjust one model.  Pass a ``ParsedModel``, or arrays x, y, z, py.

    ``z`` may be a scalar (flat terrain) or omitted when ``height`` is given.
    Raises ``ModelError`` (``GeometryError`` for undetermined geometry).
    """
    if isinstance(model, ParsedModel):
        parsed = model
    else:
        if y is None or py is None:
            raise TypeError("adjust(x, y, z, py, base=...) needs x, y and py")
        xa = np.asarray(model, float)
        za = None if z is None else np.broadcast_to(np.asarray(z, float), xa.shape).copy()
        parsed = ParsedModel(
            name=name, source=None,
            points=(tuple(points) if points is not None
                    else tuple(str(i + 1) for i in range(len(xa)))),
            x=xa, y=np.asarray(y, float), z=za, py=np.asarray(py, float),
            sigma=None if sigma is None else np.asarray(sigma, float),
            weight=None if weight is None else np.asarray(weight, float),
            base=base, height=height,
        )
    opts = AdjustOptions(base=base, height=height, centre=centre, sigma0=sigma0, method=method)
    prep = prepare(parsed, opts)
    (res,) = solve_group([prep], opts)
    if isinstance(res, FailedModel):
        raise GeometryError(res.error, model=res.model)
    return res
