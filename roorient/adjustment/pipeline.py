"""Solving a prepared stack: the rotation centre, eq. (1), least squares, eq. (2) and
the statistics, for all its models at once.

For every model of the stack (axis 0, no Python loop per model):

1. the rotation centre: the diagonalising centre of eq. (11) (x_d = weighted mean
   x, y_d = 0, z_d = weighted mean of z + y^2/z), the base (b, 0, 0), or given;
2. the design matrix of eq. (1)/(3) about it in the element set of the options
   (``roorient.elements``: the dependent elements of ``roorient.model.design_matrix``,
   or the independent ones of eq. (1i), which turn about the projection centres);
3. weighted least squares on the column-scaled system (``roorient.solve``);
   a model whose scaled condition number exceeds the limit is undetermined and
   fails with a message naming the undetermined elements
   (``roorient.adjustment.explain``);
4. the base-centred elements and their cofactor by the general eq. (2) (the
   independent elements are already about the projection centres);
5. m0 = sqrt(v^T P v / f), f = N - 5, and the statistics of ``roorient.stats``
   with sigma0 a priori when given, else m0 (a posteriori).
"""

from __future__ import annotations

import numpy as np

from roorient.adjustment.options import AdjustOptions, CentreSpec
from roorient.adjustment.stacks import PreparedStack, SolvedStack
from roorient.elements import ElementSet, element_set, projection_centres
from roorient.errors import GeometryError
from roorient.model import base_centre, diagonal_centre
from roorient.result import FailedModel
from roorient.solve import solve_stack
from roorient.stats import stack_stats

#: a model's outcome: (solved stack, row) or its failed record
Entry = tuple[SolvedStack, int] | FailedModel


def centres(prep: PreparedStack, spec: CentreSpec, elements: ElementSet | None = None
            ) -> tuple[np.ndarray, str]:
    """The rotation centre of every model (M, 3) and the name of the choice; for an
    element set that turns about the projection centres, the right one (b, 0, 0)."""
    if elements is not None and not elements.centred:
        return projection_centres(prep.base), "projection centres"
    if isinstance(spec, tuple):
        return np.tile(np.asarray(spec, float), (len(prep), 1)), "explicit"
    if spec == "base":
        return base_centre(prep.base), "base"
    if spec == "diagonal":
        return diagonal_centre(prep.x, prep.y, prep.z, prep.p), "diagonal"
    raise ValueError(f"unknown centre {spec!r}; expected 'diagonal', 'base' or (x_d, y_d, z_d)")


def stack_warnings(f: int, options: AdjustOptions) -> tuple[str, ...]:
    """The warnings of every model of a stack: the settings' notes, then the redundancy."""
    if f == 0:
        return (*options.notes, "N = 5: exact solution, no redundancy; m0 is not defined")
    if f <= 2 and options.sigma0 is not None:
        return (*options.notes, f"f = {f}: the global test has little power with so few "
                "redundant observations")
    return options.notes


def _frozen(*arrays: np.ndarray) -> None:
    for a in arrays:
        a.setflags(write=False)


def solve_prepared(prep: PreparedStack, options: AdjustOptions
                   ) -> tuple[SolvedStack, list[GeometryError | None]]:
    """Adjust every model of ``prep``; returns the solved stack (all models, in order:
    undetermined ones hold NaN) and, per model, the ``GeometryError`` of an
    undetermined model (None for a determined one)."""
    es = element_set(options.elements)
    centre, mode = centres(prep, options.centre, es)
    a = es.design(prep.x, prep.y, prep.z, centre, prep.base)
    sol = solve_stack(a, prep.py, prep.p, method=options.method, cond_limit=options.cond_limit,
                      reference=es.reference(prep.x, prep.y, prep.z, prep.p))
    t = es.to_base(centre, prep.base)
    bx = np.einsum("mij,mj->mi", t, sol.x)
    bq = t @ sol.Q @ np.swapaxes(t, -1, -2)
    f = prep.n - 5
    stats = stack_stats(a, prep.p, sol.v, sol.Q, sol.vtpv, f, base_t=t,
                        sigma0_prior=options.sigma0, levels=options.levels)
    m = len(prep)
    with np.errstate(invalid="ignore", divide="ignore"):
        m0 = np.sqrt(sol.vtpv / f) if f > 0 else np.full(m, np.nan)
    if options.sigma0 is not None:
        sigma0, source = np.full(m, float(options.sigma0)), "a priori"
    elif f > 0:
        sigma0, source = m0, "a posteriori"
    else:
        sigma0, source = np.full(m, np.nan), None
    errors: list[GeometryError | None] = [None] * m
    for i in np.flatnonzero(sol.singular).tolist():
        from roorient.adjustment.explain import explain_singular  # only for failures

        msg = explain_singular(prep.x[i], prep.y[i], prep.z[i], prep.p[i], centre[i],
                               float(sol.cond[i]), es, float(prep.base[i]))
        lines = prep.line_numbers(i)
        span = f" (lines {lines[0]}-{lines[-1]})" if lines else ""
        errors[i] = GeometryError(f"model '{prep.names[i]}'{span}: {msg}",
                                  model=prep.names[i], source=prep.sources[i],
                                  line=lines[0] if lines else None)
    _frozen(prep.x, prep.y, prep.z, prep.py, prep.p, prep.base, centre, sol.x, sol.Q, bx, bq,
            sol.v, m0, sigma0, sol.cond)
    solved = SolvedStack(
        prepared=prep, centre=centre, centre_mode=mode, x=sol.x, Q=sol.Q, base_x=bx,
        base_Q=bq, v=sol.v, m0=m0, sigma0=sigma0, sigma0_source=source,
        a_priori=options.sigma0 is not None, condition=sol.cond, stats=stats,
        levels=options.levels, warnings=stack_warnings(f, options), elements=es,
    )
    return solved, errors


def solve_entries(prep: PreparedStack, options: AdjustOptions) -> list[Entry]:
    """``solve_prepared``, as each model's outcome: (stack of the determined ones, row)
    or the failed record of an undetermined one."""
    solved, errors = solve_prepared(prep, options)
    bad = [e is not None for e in errors]
    if any(bad):
        keep = [i for i, b in enumerate(bad) if not b]
        kept = solved.take(keep) if keep else None
        row = {i: k for k, i in enumerate(keep)}
        return [failure_of(solved, i, errors[i]) if bad[i]  # type: ignore[arg-type]
                else (kept, row[i]) for i in range(len(bad))]  # type: ignore[misc]
    return [(solved, i) for i in range(len(solved))]


def failure_of(solved: SolvedStack, i: int, exc: GeometryError) -> FailedModel:
    """The failed record of an undetermined model (its message names file and line)."""
    prep = solved.prepared
    src = prep.sources[i]
    text = exc.message
    if src:
        text = f"{src if exc.line is None else f'{src}:{exc.line}'}: {text}"
    return FailedModel(prep.names[i], src, prep.n, text, exc.line)
