"""The data of a stack of models: prepared for the solver, and solved.

A stack is M models of equal N held as arrays whose axis 0 is the model (numpy
only, no Python loop per model).  ``PreparedStack`` is what
``roorient.adjustment.prepare`` checked; ``SolvedStack`` is what
``roorient.adjustment.pipeline`` made of it.  A single model is a stack of
one, and ``roorient.result.AdjustmentResult`` is a view of one member of a
solved stack.  Angles in radians, lengths in the input unit.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, fields, replace
from typing import Any

import numpy as np

from roorient.elements import DEPENDENT, ElementSet
from roorient.stats import Levels, StackStats


@dataclass(frozen=True, eq=False)
class PreparedStack:
    """Models of equal N ready for the solver; axis 0 is the model.

    Lengths in the input unit.  ``points`` are the point ids (str objects, or
    bytes from the fast reader; None: 1..N in every model); ``lines`` the file
    line of every observation (-1 where the model was given as arrays).  ``notes``
    holds per model the settings that were given but not used (a height for a model
    with a z column; ``roorient.adjustment.prepare``), None: none.
    """

    names: tuple[str, ...]
    sources: tuple[str | None, ...]
    units: tuple[str, ...]
    weightings: tuple[str, ...]
    x: np.ndarray
    y: np.ndarray
    z: np.ndarray
    py: np.ndarray
    p: np.ndarray
    base: np.ndarray
    points: np.ndarray | None
    lines: np.ndarray
    notes: tuple[tuple[str, ...], ...] | None = None

    def __len__(self) -> int:
        return len(self.names)

    @property
    def n(self) -> int:
        return int(self.x.shape[1])

    def take(self, rows: Sequence[int] | np.ndarray) -> PreparedStack:
        """The models ``rows`` of the stack, in that order."""
        idx = np.asarray(rows, dtype=np.intp)
        pick = idx.tolist()
        return PreparedStack(
            names=tuple(self.names[i] for i in pick),
            sources=tuple(self.sources[i] for i in pick),
            units=tuple(self.units[i] for i in pick),
            weightings=tuple(self.weightings[i] for i in pick),
            x=self.x[idx], y=self.y[idx], z=self.z[idx], py=self.py[idx], p=self.p[idx],
            base=self.base[idx], points=None if self.points is None else self.points[idx],
            lines=self.lines[idx],
            notes=None if self.notes is None else tuple(self.notes[i] for i in pick),
        )

    def keep(self, mask: np.ndarray) -> PreparedStack:
        """The observations where ``mask`` (M, N) is True; every model keeps as many."""
        m = len(self)
        k = int(np.count_nonzero(mask[0])) if m else 0

        def cut(a: np.ndarray) -> np.ndarray:
            return a[mask].reshape(m, k)

        return PreparedStack(
            names=self.names, sources=self.sources, units=self.units,
            weightings=self.weightings, x=cut(self.x), y=cut(self.y), z=cut(self.z),
            py=cut(self.py), p=cut(self.p), base=self.base,
            points=cut(self.point_array()), lines=cut(self.lines), notes=self.notes,
        )

    def with_weights(self, p: np.ndarray) -> PreparedStack:
        from dataclasses import replace

        return replace(self, p=p)

    def point_array(self) -> np.ndarray:
        """The point ids as an (M, N) array of str objects or bytes."""
        if self.points is not None:
            return self.points
        one = np.array([str(k + 1) for k in range(self.n)], dtype=object)
        return np.broadcast_to(one, self.x.shape)

    def point_ids(self, i: int) -> tuple[str, ...]:
        if self.points is None:
            return tuple(str(k + 1) for k in range(self.n))
        row = self.points[i].tolist()
        if self.points.dtype.kind == "S":
            return tuple(b.decode("utf-8") for b in row)
        return tuple(row)

    def notes_of(self, i: int) -> tuple[str, ...]:
        """The settings of model ``i`` that were given but not used (one line each)."""
        return () if self.notes is None else self.notes[i]

    def line_numbers(self, i: int) -> tuple[int, ...]:
        row = self.lines[i]
        if row.size == 0 or row[0] < 0:
            return ()
        return tuple(row.tolist())

    def member(self, i: int) -> PreparedModel:
        return PreparedModel(self, i)


@dataclass(frozen=True, eq=False)
class PreparedModel:
    """Member ``index`` of a prepared stack (a view: arrays over its N points)."""

    stack: PreparedStack
    index: int

    @property
    def name(self) -> str:
        return self.stack.names[self.index]

    @property
    def source(self) -> str | None:
        return self.stack.sources[self.index]

    @property
    def unit(self) -> str:
        return self.stack.units[self.index]

    @property
    def weighting(self) -> str:
        return self.stack.weightings[self.index]

    @property
    def x(self) -> np.ndarray:
        return self.stack.x[self.index]

    @property
    def y(self) -> np.ndarray:
        return self.stack.y[self.index]

    @property
    def z(self) -> np.ndarray:
        return self.stack.z[self.index]

    @property
    def py(self) -> np.ndarray:
        return self.stack.py[self.index]

    @property
    def p(self) -> np.ndarray:
        return self.stack.p[self.index]

    @property
    def base(self) -> float:
        return float(self.stack.base[self.index])

    @property
    def points(self) -> tuple[str, ...]:
        return self.stack.point_ids(self.index)

    @property
    def lines(self) -> tuple[int, ...]:
        return self.stack.line_numbers(self.index)


def _take_stats(stats: StackStats, idx: np.ndarray) -> StackStats:
    return replace(stats, **{f.name: getattr(stats, f.name)[idx] for f in fields(stats)
                             if isinstance(getattr(stats, f.name), np.ndarray)})


@dataclass(frozen=True, eq=False)
class SolvedStack:
    """A prepared stack adjusted: eq. (1) about ``centre``, solved, and eq. (2).

    ``x``/``Q`` are the elements (db_y, db_z, dkappa, dphi, domega, or those of
    ``elements``) about the rotation centre and their cofactor matrix (A^T P A)^-1; ``base_x`` /
    ``base_Q`` the base-centred elements of eq. (2).  ``m0`` is NaN where
    f = 0; ``sigma0`` (a priori, else m0) is NaN where neither exists.
    ``extras`` holds per model the logs of snooping or IRLS (None: none).
    """

    prepared: PreparedStack
    centre: np.ndarray
    centre_mode: str
    x: np.ndarray
    Q: np.ndarray
    base_x: np.ndarray
    base_Q: np.ndarray
    v: np.ndarray
    m0: np.ndarray
    sigma0: np.ndarray
    sigma0_source: str | None
    a_priori: bool
    condition: np.ndarray
    stats: StackStats
    levels: Levels
    warnings: tuple[str, ...]
    extras: tuple[dict[str, Any] | None, ...] | None = None
    #: the element set of ``x`` (``roorient.elements``); ``base_x`` is about the
    #: projection centres in either
    elements: ElementSet = DEPENDENT

    def __len__(self) -> int:
        return len(self.prepared)

    @property
    def n(self) -> int:
        return self.prepared.n

    @property
    def redundancy(self) -> int:
        return self.prepared.n - 5

    def take(self, rows: Sequence[int] | np.ndarray) -> SolvedStack:
        """The models ``rows`` of the stack, in that order."""
        idx = np.asarray(rows, dtype=np.intp)
        extras = None if self.extras is None else tuple(self.extras[i] for i in idx.tolist())
        return replace(
            self, prepared=self.prepared.take(idx), centre=self.centre[idx],
            x=self.x[idx], Q=self.Q[idx], base_x=self.base_x[idx], base_Q=self.base_Q[idx],
            v=self.v[idx], m0=self.m0[idx], sigma0=self.sigma0[idx],
            condition=self.condition[idx], stats=_take_stats(self.stats, idx), extras=extras,
        )

    def with_extras(self, extras: Sequence[dict[str, Any] | None]) -> SolvedStack:
        return replace(self, extras=tuple(extras))
