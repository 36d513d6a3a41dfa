"""The model ids met so far in a file and the line where each began, compactly.

Both paths of the table reader keep them here, so that "model 'M' appears again after
other models" is decided once, on millions of models.
"""

from __future__ import annotations

import numpy as np


class SeenIds:
    """The model ids met so far and the line where each began, compactly.

    Ids are kept as sorted fixed-width byte arrays with their lines (about
    16-30 bytes per model instead of ~150 for a dict of str), so that the check
    "this model appears again" costs little memory on files of millions of
    models.  Ids from the fast path arrive as byte arrays; others are encoded
    as UTF-8.  New ids collect in a small dict that is merged into the arrays.
    """

    def __init__(self) -> None:
        self.runs: list[tuple[np.ndarray, np.ndarray]] = []  # (sorted ids, lines)
        self.recent: dict[bytes, int] = {}
        #: the failure a line that is no text and whose id cannot be read leaves for the
        #: group of the next data row (``roorient.io.table.read_groups``), across chunks
        self.pending: tuple[str, int] | None = None

    @property
    def started(self) -> bool:
        """Whether any id was met (a chunk of a file after its first data rows)."""
        return bool(self.recent or self.runs)

    @staticmethod
    def _key(name: str) -> bytes:
        return name.encode("utf-8")

    def get(self, name: str) -> int | None:
        key = self._key(name)
        if key in self.recent:
            return self.recent[key]
        probe = np.array([key])
        for ids, lines in self.runs:
            i = int(np.searchsorted(ids, probe)[0])
            if i < ids.size and ids[i] == key:
                return int(lines[i])
        return None

    def add(self, name: str, line: int) -> None:
        self.recent[self._key(name)] = line
        if len(self.recent) >= 4096:
            self._flush()

    def any_of(self, ids: np.ndarray) -> bool:
        """Whether any of these ids (a bytes array or uint64 words) was seen."""
        keys = _as_bytes(ids)
        if self.recent and any(k in self.recent for k in keys.tolist()):
            return True
        for run, _ in self.runs:
            i = np.searchsorted(run, keys)
            i[i >= run.size] = run.size - 1
            if np.any(run[i] == keys):
                return True
        return False

    def add_many(self, ids: np.ndarray, lines: np.ndarray) -> None:
        self._flush()
        keys = _as_bytes(ids)
        order = np.argsort(keys, kind="stable")
        self.runs.append((keys[order], np.asarray(lines, dtype=np.int64)[order]))
        self._merge()

    def _flush(self) -> None:
        if self.recent:
            keys = np.array(list(self.recent))
            lines = np.fromiter(self.recent.values(), dtype=np.int64, count=len(self.recent))
            self.recent = {}
            order = np.argsort(keys, kind="stable")
            self.runs.append((keys[order], lines[order]))
            self._merge()

    def _merge(self) -> None:
        # keep few runs: merge the two last while the last is not much smaller
        while len(self.runs) > 1 and self.runs[-1][0].size * 2 >= self.runs[-2][0].size:
            (a, la), (b, lb) = self.runs[-2], self.runs[-1]
            width = max(a.dtype.itemsize, b.dtype.itemsize)
            keys = np.concatenate([a.astype(f"S{width}"), b.astype(f"S{width}")])
            lines = np.concatenate([la, lb])
            order = np.argsort(keys, kind="stable")
            self.runs[-2:] = [(keys[order], lines[order])]


def _as_bytes(ids: np.ndarray) -> np.ndarray:
    """uint64 words of the word path (little-endian, NUL-padded) as a bytes array."""
    if ids.dtype.kind == "S":
        return ids
    return np.ascontiguousarray(ids).astype("<u8").view("S8")


