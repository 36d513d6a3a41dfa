"""What the fast path of the table reader yields: ``ParsedBlock`` and ``CHUNK_END``.

A ``ParsedBlock`` holds consecutive complete models of a parallax file as columns (read
by ``roorient.io.fast``); ``.model(i)`` is model ``i`` exactly as the careful reader
(``roorient.io.careful``) gives it.
"""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass, field

import numpy as np

from roorient.io.careful import ParsedModel

#: longest model or point id the fast path handles (bytes)
MAX_ID = 48


@dataclass(frozen=True)
class ParsedBlock:
    """Consecutive complete models read by the fast path, as columns.

    Rows of model ``i`` are ``offsets[i]:offsets[i + 1]``; row ``r`` of the
    block is line ``line0 + r`` of the file (a clean chunk has no blank or
    comment lines).  ``points`` are the point ids as bytes (None when the file
    has no point column: then the ids are 1, 2, ... within each model).
    """

    source: str
    names: list[str]
    offsets: np.ndarray
    line0: int
    x: np.ndarray
    y: np.ndarray
    z: np.ndarray | None
    py: np.ndarray
    sigma: np.ndarray | None
    weight: np.ndarray | None
    base: np.ndarray | None  # (M,) from a base column, else None
    base_meta: float | None
    height: float | None
    unit: str
    chunk: bytes = b""  # the chunk's text, for the point ids
    point_span: tuple[np.ndarray, np.ndarray] | None = None  # byte offsets of point ids
    meta: dict[str, str] = field(default_factory=dict)

    def __len__(self) -> int:
        return len(self.names)

    @property
    def counts(self) -> np.ndarray:
        return np.diff(self.offsets)

    def point_ids(self, i: int) -> tuple[str, ...]:
        a, b = int(self.offsets[i]), int(self.offsets[i + 1])
        if self.point_span is None:
            return tuple(str(k + 1) for k in range(b - a))
        s, e = self.point_span[0][a:b].tolist(), self.point_span[1][a:b].tolist()
        text = self.chunk
        return tuple(text[p:q].decode("ascii") for p, q in zip(s, e))

    def point_array(self) -> np.ndarray | None:
        """All point ids of the block as a fixed-width bytes array (None: no point column)."""
        if self.point_span is None:
            return None
        a = np.frombuffer(self.chunk + bytes(8), dtype=np.uint8)
        out = fixed_width(a, *self.point_span, limit=None)
        assert out is not None
        return out

    def model(self, i: int) -> ParsedModel:
        """Model ``i`` as the careful reader would have given it."""
        a, b = int(self.offsets[i]), int(self.offsets[i + 1])

        def cut(arr: np.ndarray | None) -> np.ndarray | None:
            return None if arr is None else arr[a:b]

        base = float(self.base[i]) if self.base is not None else self.base_meta
        return ParsedModel(
            name=self.names[i], source=self.source, points=self.point_ids(i),
            x=self.x[a:b], y=self.y[a:b], z=cut(self.z), py=self.py[a:b],
            sigma=cut(self.sigma), weight=cut(self.weight), base=base, height=self.height,
            unit=self.unit, lines=tuple(range(self.line0 + a, self.line0 + b)),
            meta=dict(self.meta),
        )

    def models(self) -> Iterator[ParsedModel]:
        for i in range(len(self.names)):
            yield self.model(i)


class ChunkEnd:
    """Marks the end of the models of one carefully read chunk (``read_blocks`` only),
    so that a consumer can process them without waiting for more input."""

    def __repr__(self) -> str:
        return "CHUNK_END"


CHUNK_END = ChunkEnd()


def fixed_width(a: np.ndarray, start: np.ndarray, end: np.ndarray,
                limit: int | None = MAX_ID) -> np.ndarray | None:
    """The fields a[start:end] as a fixed-width bytes array, or None if unsuitable."""
    length = end - start
    if length.size == 0:
        return None
    w = int(length.max())
    if int(length.min()) == 0 or (limit is not None and w > limit):
        return None
    k = np.arange(w)
    idx = start[:, None] + k
    np.minimum(idx, a.size - 1, out=idx)
    mat = a[idx]
    mat[k >= length[:, None]] = 0
    return np.ascontiguousarray(mat).view(f"S{w}").ravel()


