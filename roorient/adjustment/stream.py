"""Streams of models through the pipeline, in stacks: ``adjust``, ``adjust_many`` and the
chunks the command line writes.

A stream of ``ParsedModel`` / ``ParsedBlock`` items (``roorient.io.parallax.
read_models(..., blocks=True)`` gives both) is cut into chunks: a block of the
fast reader is one chunk; single models are collected up to ``chunk`` of them,
or until the reader marks the end of a carefully read piece (``CHUNK_END``), so
that records stream out without waiting for more input.  Each chunk is checked
on whole arrays (``prepare``), its models of equal N are solved as one stack
(``pipeline``), snooped or reweighted when asked (``robust``), and comes out as
a ``SolvedChunk``: the outcome of each model in input order.

A single model is a chunk of one: every caller goes through the same steps, and
no caller chooses between paths.
"""

from __future__ import annotations

from collections.abc import Iterable, Iterator, Sequence
from dataclasses import dataclass

import numpy as np

from roorient.adjustment.options import AdjustOptions, CentreSpec
from roorient.adjustment.pipeline import Entry, solve_entries, solve_prepared
from roorient.adjustment.prepare import check_chunk, failed_record, prepare
from roorient.adjustment.stacks import SolvedStack
from roorient.errors import GeometryError, InputError
from roorient.io.fast import CHUNK_END, ChunkEnd, ParsedBlock
from roorient.io.parallax import ParsedModel
from roorient.record import dumps, encode
from roorient.result import AdjustmentResult, FailedModel

__all__ = ["AdjustOptions", "CentreSpec", "SolvedChunk", "adjust", "adjust_chunks",
           "adjust_many", "prepare", "solve_chunk"]

Result = AdjustmentResult | FailedModel


@dataclass(frozen=True)
class SolvedChunk:
    """The outcome of consecutive models, in input order."""

    entries: list[Entry]
    stacks: list[SolvedStack]

    def __len__(self) -> int:
        return len(self.entries)

    def results(self) -> list[Result]:
        """Result objects (views of the stacks) in input order."""
        return [e if isinstance(e, FailedModel) else AdjustmentResult(e[0], e[1])
                for e in self.entries]

    def checks(self) -> list[tuple[str, ...]]:
        """The plausibility warnings of every model (``roorient.adjustment.checks``), in
        input order (empty for a failed model)."""
        from roorient.adjustment.checks import model_checks

        found = {id(s): model_checks(s) for s in self.stacks}
        return [() if isinstance(e, FailedModel) else found[id(e[0])][e[1]]
                for e in self.entries]

    def records(self, angle_unit: str = "rad", residuals: bool = True,
                effects: bool = False) -> list[str]:
        """The JSON text of every model's record (``roorient.record``), in input order;
        each stack is encoded once, in bulk."""
        texts = {id(s): encode(s, angle_unit, residuals, effects) for s in self.stacks}
        return [dumps(e.to_dict(angle_unit, residuals)) if isinstance(e, FailedModel)
                else texts[id(e[0])][e[1]] for e in self.entries]


def solve_chunk(chunk: ParsedBlock | Sequence[ParsedModel], options: AdjustOptions
                ) -> SolvedChunk:
    """Check, solve (and snoop or reweight) the models of one chunk.

    ``InputError`` (no base, no height: the input is unusable) propagates.
    """
    errors, groups = check_chunk(chunk, options)
    names, sources, counts = _identity(chunk)
    for exc in errors:
        if isinstance(exc, InputError):
            raise exc
    entries: list[Entry | None] = [
        None if exc is None else failed_record(names[i], sources[i], counts[i], exc)
        for i, exc in enumerate(errors)]
    stacks: list[SolvedStack] = []
    for prep, where in groups:
        if options.snoop or options.robust:
            from roorient.adjustment.robust import solve_robust

            outcome = solve_robust(prep, options)
        else:
            outcome = solve_entries(prep, options)
        for i, got in zip(where.tolist(), outcome):
            entries[i] = got
        stacks.extend(_distinct([e[0] for e in outcome if not isinstance(e, FailedModel)]))
    return SolvedChunk([e for e in entries if e is not None], stacks)


def _distinct(stacks: list[SolvedStack]) -> list[SolvedStack]:
    seen: dict[int, SolvedStack] = {}
    for s in stacks:
        seen.setdefault(id(s), s)
    return list(seen.values())


def _identity(chunk: ParsedBlock | Sequence[ParsedModel]
              ) -> tuple[list[str], list[str | None], list[int]]:
    if isinstance(chunk, ParsedBlock):
        return (list(chunk.names), [chunk.source] * len(chunk),
                np.diff(chunk.offsets).tolist())
    return [m.name for m in chunk], [m.source for m in chunk], [m.n for m in chunk]


def adjust_chunks(
    items: Iterable[ParsedBlock | ParsedModel | ChunkEnd],
    options: AdjustOptions | None = None,
    *,
    chunk: int = 4096,
) -> Iterator[SolvedChunk]:
    """Adjust a stream of blocks and models; one ``SolvedChunk`` per block, per piece
    the reader finished, or per ``chunk`` single models."""
    opts = options or AdjustOptions()
    buffer: list[ParsedModel] = []
    for item in items:
        if item is CHUNK_END or isinstance(item, ChunkEnd):
            if buffer:  # the reader finished a piece: do not wait for more input
                yield solve_chunk(buffer, opts)
                buffer = []
        elif isinstance(item, ParsedBlock):
            if buffer:
                yield solve_chunk(buffer, opts)
                buffer = []
            yield solve_chunk(item, opts)
        else:
            buffer.append(item)
            if len(buffer) >= chunk:
                yield solve_chunk(buffer, opts)
                buffer = []
    if buffer:
        yield solve_chunk(buffer, opts)


def adjust_many(
    models: Iterable[ParsedModel | ParsedBlock | ChunkEnd],
    options: AdjustOptions | None = None,
    *,
    chunk: int = 4096,
) -> Iterator[Result]:
    """Adjust a stream of models, in input order, stacking up to ``chunk`` at a time.

    A model that cannot be adjusted yields a ``FailedModel``; the stream goes on.
    ``InputError`` (a whole input unusable) propagates.
    """
    for solved in adjust_chunks(models, options, chunk=chunk):
        yield from solved.results()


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
    elements: str = "dependent",
    options: AdjustOptions | None = None,
) -> AdjustmentResult:
    """Adjust one model.  Pass a ``ParsedModel``, or arrays x, y, z, py.

    ``z`` may be a scalar (flat terrain) or omitted when ``height`` is given.
    ``elements``: "dependent" (eq. 1) or "independent" (eq. 1i, ``roorient.elements``).
    ``options`` replaces base, height, centre, sigma0, method and elements when given.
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
    opts = options or AdjustOptions(base=base, height=height, centre=centre, sigma0=sigma0,
                                    method=method, elements=elements)
    errors, groups = check_chunk([parsed], opts)
    if errors[0] is not None:
        raise errors[0]
    prep = groups[0][0]
    if opts.snoop or opts.robust:
        from roorient.adjustment.robust import solve_robust

        (entry,) = solve_robust(prep, opts)
        if isinstance(entry, FailedModel):
            raise GeometryError(entry.error, model=parsed.name)
        return AdjustmentResult(*entry)
    solved, failures = solve_prepared(prep, opts)
    if failures[0] is not None:
        raise GeometryError(failures[0].message, model=parsed.name)
    return AdjustmentResult(solved, 0)
