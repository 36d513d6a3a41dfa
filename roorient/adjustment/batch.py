"""Adjusting a stream of many models: stacked, chunk by chunk, in input order.

``adjust_batches`` takes what ``roorient.io.parallax.read_models(..., blocks=True)``
yields (columnar ``ParsedBlock`` objects and single ``ParsedModel`` objects)
and yields one ``Chunk`` per block (or per ``chunk`` single models).  A chunk
holds the outcome of each of its models, in input order: either a row of a
``Stack`` (models of equal N solved together, kept as arrays) or a result
object (``AdjustmentResult`` / ``FailedModel``) from ``roorient.adjustment.stream``.

The arithmetic is that of ``api.solve_group`` on the same stack: the checks of
``api.prepare`` are done on whole arrays, the determined models of equal N are
solved by one ``solve_stack`` call, and every model that needs a message (too
few points, z <= 0, no base, undetermined geometry ...) goes through
``api`` itself, so that its record and message are exactly those of a single
adjustment.  There is no Python loop per model in the hot path.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Iterator, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from roorient.adjustment import stream as api
from roorient.adjustment.stream import AdjustOptions, Prepared
from roorient.errors import ModelError
from roorient.io.fast import CHUNK_END, ChunkEnd, ParsedBlock
from roorient.io.parallax import ParsedModel
from roorient.model import (
    base_centre,
    design_matrix,
    diagonal_centre,
    reference_scale,
    to_base_matrix,
)
from roorient.result import AdjustmentResult, FailedModel
from roorient.solve import solve_stack
from roorient.stats import Levels, StackStats, stack_stats

Result = AdjustmentResult | FailedModel


@dataclass(frozen=True)
class Stack:
    """Determined models of equal N adjusted as one stack; axis 0 is the model.

    Values as in ``AdjustmentResult`` (angles in radians, lengths in the input
    unit).  ``m0`` is None when f = 0; ``sigma0`` is None when neither an a
    priori value nor m0 exists.  ``model_of(i)`` gives the i-th model as parsed
    (for the reference path and the point ids).
    """

    names: list[str]
    source: str | None
    n: int
    base: np.ndarray
    centre: np.ndarray
    centre_mode: str
    x: np.ndarray
    Q: np.ndarray
    base_x: np.ndarray
    base_Q: np.ndarray
    m0: np.ndarray | None
    sigma0: np.ndarray | None
    sigma0_source: str | None
    condition: np.ndarray
    v: np.ndarray
    p: np.ndarray
    weighting: str
    unit: str
    model_of: Callable[[int], ParsedModel]
    points_of: Callable[[], np.ndarray | None]
    stats: StackStats | None = None  # roorient.stats of the stack (as api.solve_group)
    levels: Levels | None = None

    def __len__(self) -> int:
        return len(self.names)

    @property
    def redundancy(self) -> int:
        return self.n - 5

    def rows(self, lo: int, hi: int) -> Stack:
        """Models lo..hi-1 of the stack, as a stack (for rendering in slices)."""
        from dataclasses import fields, replace

        def cut(v: Any) -> Any:
            return v[lo:hi] if isinstance(v, np.ndarray) else v

        stats = None
        if self.stats is not None:
            stats = replace(self.stats, **{f.name: cut(getattr(self.stats, f.name))
                                           for f in fields(self.stats)})
        model_of, points_of = self.model_of, self.points_of

        def points() -> np.ndarray | None:
            pa = points_of()
            return None if pa is None else pa[lo:hi]

        return replace(
            self, names=self.names[lo:hi], base=self.base[lo:hi], centre=self.centre[lo:hi],
            x=self.x[lo:hi], Q=self.Q[lo:hi], base_x=self.base_x[lo:hi],
            base_Q=self.base_Q[lo:hi], m0=cut(self.m0), sigma0=cut(self.sigma0),
            condition=self.condition[lo:hi], v=self.v[lo:hi], p=self.p[lo:hi],
            model_of=lambda k: model_of(lo + k), points_of=points, stats=stats,
        )

    def reference(self, i: int, options: AdjustOptions) -> Result:
        """Model ``i`` adjusted on its own by ``roorient.adjustment.stream`` (the reference)."""
        return api._adjust_chunk([self.model_of(i)], options)[0]

    def results(self, options: AdjustOptions) -> list[Result]:
        """Every model of the stack through ``roorient.adjustment.stream`` (same stack, same numbers)."""
        return api._adjust_chunk([self.model_of(i) for i in range(len(self))], options)


Entry = tuple[Stack, int] | AdjustmentResult | FailedModel


@dataclass(frozen=True)
class Chunk:
    """The outcome of consecutive models, in input order."""

    entries: list[Entry]
    stacks: list[Stack]

    def __len__(self) -> int:
        return len(self.entries)


def adjust_batches(
    items: Iterable[ParsedBlock | ParsedModel | ChunkEnd],
    options: AdjustOptions | None = None,
    *,
    chunk: int = 4096,
) -> Iterator[Chunk]:
    """Adjust a stream of blocks and models; one ``Chunk`` per block or ``chunk`` models.

    ``InputError`` (no base, no height: the input is unusable) propagates.
    """
    opts = options or AdjustOptions()
    buffer: list[ParsedModel] = []
    for item in items:
        if item is CHUNK_END or isinstance(item, ChunkEnd):
            if buffer:  # the reader finished a chunk: do not wait for more input
                yield _models_chunk(buffer, opts)
                buffer = []
        elif isinstance(item, ParsedBlock):
            if buffer:
                yield _models_chunk(buffer, opts)
                buffer = []
            yield _block_chunk(item, opts)
        else:
            buffer.append(item)
            if len(buffer) >= chunk:
                yield _models_chunk(buffer, opts)
                buffer = []
    if buffer:
        yield _models_chunk(buffer, opts)


def results(chunks: Iterable[Chunk], options: AdjustOptions) -> Iterator[Result]:
    """The result objects of a chunk stream (through ``api``, for library use and tests)."""
    for ch in chunks:
        done: dict[int, list[Result]] = {id(s): s.results(options) for s in ch.stacks}
        for e in ch.entries:
            if isinstance(e, tuple):
                yield done[id(e[0])][e[1]]
            else:
                yield e


# -- single models (the careful reader's output, small files) ----------------------------
def _models_chunk(models: list[ParsedModel], opts: AdjustOptions) -> Chunk:
    entries: list[Entry | None] = [None] * len(models)
    # a stack shares N, the source, the unit and the weighting (its records' constants)
    groups: dict[tuple[int, str | None, str, str], list[tuple[int, Prepared]]] = {}
    for i, m in enumerate(models):
        try:
            prep = api.prepare(m, opts)
        except ModelError:
            entries[i] = api._adjust_chunk([m], opts)[0]
            continue
        key = (prep.py.shape[0], prep.source, prep.unit, prep.weighting)
        groups.setdefault(key, []).append((i, prep))
    stacks: list[Stack] = []
    for (n, *_), items in groups.items():
        idx = [i for i, _ in items]
        preps = [p for _, p in items]
        st, bad = _solve(
            names=[p.name for p in preps], source=preps[0].source, n=n,
            x=np.stack([p.x for p in preps]), y=np.stack([p.y for p in preps]),
            z=np.stack([p.z for p in preps]), py=np.stack([p.py for p in preps]),
            p=np.stack([p.p for p in preps]), base=np.array([p.base for p in preps]),
            weighting=preps[0].weighting, unit=preps[0].unit, opts=opts,
            model_of=_picker(models, idx), points_of=_points_of(preps),
        )
        _place(entries, idx, st, bad, stacks, _picker(models, idx), opts)
    return Chunk([e for e in entries if e is not None], stacks)


def _picker(models: list[ParsedModel], idx: list[int]) -> Callable[[int], ParsedModel]:
    return lambda k: models[idx[k]]


def _block_picker(block: ParsedBlock, sel: np.ndarray) -> Callable[[int], ParsedModel]:
    return lambda k: block.model(int(sel[k]))


def _points_of(preps: list[Prepared]) -> Callable[[], np.ndarray | None]:
    return lambda: np.array([p.points for p in preps], dtype=object)


def _place(
    entries: list[Entry | None], idx: Sequence[int], st: Stack | None, bad: np.ndarray,
    stacks: list[Stack], model: Callable[[int], ParsedModel], opts: AdjustOptions,
) -> None:
    """Put a solved group into ``entries``: stack rows, and api results for the bad ones."""
    row = 0
    for k, i in enumerate(idx):
        if bad[k]:
            entries[i] = api._adjust_chunk([model(k)], opts)[0]
        else:
            assert st is not None
            entries[i] = (st, row)
            row += 1
    if st is not None and len(st):
        stacks.append(st)


# -- blocks (the fast reader's output) ----------------------------------------------------
def _block_chunk(block: ParsedBlock, opts: AdjustOptions) -> Chunk:
    m = len(block)
    counts = block.counts
    offsets = block.offsets
    entries: list[Entry | None] = [None] * m
    model_ids = np.repeat(np.arange(m), counts)

    def per_model_all(ok_rows: np.ndarray) -> np.ndarray:
        bad_rows = np.flatnonzero(~ok_rows)
        ok = np.ones(m, dtype=bool)
        ok[model_ids[bad_rows]] = False
        return ok

    slow = counts < 5
    if opts.base is not None:
        base = np.full(m, float(opts.base))
    elif block.base is not None:
        base = block.base.astype(float)
    elif block.base_meta is not None:
        base = np.full(m, float(block.base_meta))
    else:
        base = np.full(m, np.nan)
    with np.errstate(invalid="ignore"):
        slow |= ~(np.isfinite(base) & (base > 0))
    height = opts.height if opts.height is not None else block.height
    if block.z is not None:
        z = block.z
    elif height is not None:
        z = np.full(block.x.shape, float(height))
    else:
        z = None
    if z is None:
        slow[:] = True
        z = np.ones(block.x.shape)
    with np.errstate(all="ignore"):
        slow |= ~per_model_all(z > 0)
        if block.sigma is not None:
            p = 1.0 / block.sigma ** 2
            weighting = "sigma"
        elif block.weight is not None:
            p = block.weight.copy()
            weighting = "weight"
        else:
            p = np.ones(block.x.shape)
            weighting = "unit"
        fine = np.isfinite(block.y * block.y / z) & np.isfinite(p) & (p != 0)
    slow |= ~per_model_all(fine)
    for i in np.flatnonzero(slow).tolist():
        entries[i] = api._adjust_chunk([block.model(i)], opts)[0]
    stacks: list[Stack] = []
    good = np.flatnonzero(~slow)
    if good.size:
        pts_cache: list[np.ndarray | None] = []

        def all_points() -> np.ndarray | None:
            if not pts_cache:
                pts_cache.append(block.point_array())
            return pts_cache[0]

        for n in np.unique(counts[good]).tolist():
            sel = good[counts[good] == n]
            rows = offsets[sel][:, None] + np.arange(n)
            names = [block.names[i] for i in sel.tolist()]

            def points_of(rows: np.ndarray = rows) -> np.ndarray | None:
                pa = all_points()
                if pa is None:
                    return None
                return pa[rows]

            st, bad = _solve(
                names=names, source=block.source, n=n, x=block.x[rows], y=block.y[rows],
                z=z[rows], py=block.py[rows], p=p[rows], base=base[sel], weighting=weighting,
                unit=block.unit, opts=opts,
                model_of=_block_picker(block, sel), points_of=points_of,
            )
            _place(entries, sel.tolist(), st, bad, stacks, _block_picker(block, sel), opts)
    return Chunk([e for e in entries if e is not None], stacks)


def _centre(x: np.ndarray, y: np.ndarray, z: np.ndarray, p: np.ndarray, base: np.ndarray,
            spec: api.CentreSpec) -> tuple[np.ndarray, str]:
    if isinstance(spec, tuple):
        return np.tile(np.asarray(spec, float), (x.shape[0], 1)), "explicit"
    if spec == "base":
        return base_centre(base), "base"
    if spec == "diagonal":
        return diagonal_centre(x, y, z, p), "diagonal"
    raise ValueError(f"unknown centre {spec!r}; expected 'diagonal', 'base' or (x_d, y_d, z_d)")


def _solve(
    *, names: list[str], source: str | None, n: int, x: np.ndarray, y: np.ndarray,
    z: np.ndarray, py: np.ndarray, p: np.ndarray, base: np.ndarray, weighting: str,
    unit: str, opts: AdjustOptions, model_of: Callable[[int], ParsedModel],
    points_of: Callable[[], np.ndarray | None],
) -> tuple[Stack | None, np.ndarray]:
    """``api.solve_group`` on arrays; returns the stack of determined models and a mask
    of the undetermined ones (those go through ``api`` for their message)."""
    centre, mode = _centre(x, y, z, p, base, opts.centre)
    a = design_matrix(x, y, z, centre)
    sol = solve_stack(a, py, p, method=opts.method, cond_limit=opts.cond_limit,
                      reference=reference_scale(x, y, z, p))
    bad = np.asarray(sol.singular, dtype=bool)
    if opts.snoop or opts.robust:
        bad = np.ones(len(names), dtype=bool)  # iterative: roorient.adjustment.robust, model by model
    t = to_base_matrix(centre, base)
    bx = np.einsum("mij,mj->mi", t, sol.x)
    bq = t @ sol.Q @ np.swapaxes(t, -1, -2)
    f = n - 5
    keep_rows = np.flatnonzero(~bad)
    if keep_rows.size == 0:
        return None, bad
    k = keep_rows if bad.any() else slice(None)
    levels = opts.levels
    stats = stack_stats(a[k], p[k], sol.v[k], sol.Q[k], sol.vtpv[k], f, base_t=t[k],
                        sigma0_prior=opts.sigma0, levels=levels)
    m0 = np.sqrt(sol.vtpv[k] / f) if f > 0 else None
    if opts.sigma0 is not None:
        sigma0: np.ndarray | None = np.full(keep_rows.size, float(opts.sigma0))
        s0_source: str | None = "a priori"
    elif m0 is not None:
        sigma0, s0_source = m0, "a posteriori"
    else:
        sigma0, s0_source = None, None
    kept_names = names if not bad.any() else [names[i] for i in keep_rows.tolist()]

    def kept_model(j: int) -> ParsedModel:
        return model_of(int(keep_rows[j]))

    def kept_points() -> np.ndarray | None:
        pa = points_of()
        return None if pa is None else pa[k]

    st = Stack(
        names=kept_names, source=source, n=n, base=base[k], centre=centre[k],
        centre_mode=mode, x=sol.x[k], Q=sol.Q[k], base_x=bx[k], base_Q=bq[k], m0=m0,
        sigma0=sigma0, sigma0_source=s0_source, condition=sol.cond[k], v=sol.v[k],
        p=p[k], weighting=weighting, unit=unit, model_of=kept_model, points_of=kept_points,
        stats=stats, levels=levels,
    )
    return st, bad
