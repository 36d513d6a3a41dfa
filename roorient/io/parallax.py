"""Reading parallax files.

Format (see the README, "Input format"):

* an optional block of metadata lines before the header, ``# key: value``
  (``base``, ``height``, ``unit``, ``model``; other keys are kept as metadata);
  any other line starting with ``#`` is a comment;
* a header row naming the columns, case-insensitive, in any order:
  ``point`` (optional), ``x``, ``y``, ``z`` (optional when a height is given),
  ``py``, optional ``sigma`` or ``weight``, optional ``model``, optional ``base``
  (the aliases are the ``PARALLAX`` kind of ``roorient.io.kinds``);
* the delimiter is ``,``, ``;`` or tab, detected from the header.  With ``;``
  or tab, a decimal comma (``12,5``) is read as a decimal point.

Rows of one model must be contiguous.  A model id that appears again after
other models is not merged: that block becomes a failed model with a message.

Errors that make the whole file unreadable raise ``InputError`` (exit code 2);
a bad row fails only its model: the model is yielded with ``error`` set.

The file is read by the one table reader (``roorient.io.table``): row by row
(``roorient.io.careful``), and in big chunks with numpy where a chunk is clean
(``roorient.io.fast``); the models are the same either way.
"""

from __future__ import annotations

from collections.abc import Iterator
from pathlib import Path
from typing import IO, Any

from roorient.io.blocks import CHUNK_END, ChunkEnd, ParsedBlock
from roorient.io.careful import ParsedModel
from roorient.io.fast import read_blocks
from roorient.io.kinds import PARALLAX
from roorient.io.table import MAX_LINE, MAX_MAGNITUDE, open_source

__all__ = ["CHUNK_END", "MAX_LINE", "MAX_MAGNITUDE", "PARALLAX", "ChunkEnd", "ParsedBlock",
           "ParsedModel", "open_source", "read_models"]


def read_models(
    source: str | Path | IO[bytes] | IO[str],
    *,
    name: str | None = None,
    warnings: list[str] | None = None,
    blocks: bool = False,
) -> Iterator[Any]:
    """Yield the models of a parallax CSV, one ``ParsedModel`` each, as they are read.

    ``source`` is a path, ``"-"`` is not special here (the CLI opens stdin);
    a binary or text stream is read as it is.  ``warnings`` collects
    non-fatal remarks (unknown columns, Latin-1 text) when a list is given.
    With ``blocks=True`` the clean parts of a large file come as columnar
    ``ParsedBlock`` objects (many models each), with ``CHUNK_END`` after the models
    of each carefully read chunk, and the rest as ``ParsedModel``; the models are the
    same either way.
    """
    stream, label, owned = open_source(source, name)
    sink = warnings if warnings is not None else []
    try:
        for item in read_blocks(stream, str(label), sink):
            if blocks:
                yield item
            elif isinstance(item, ParsedBlock):
                yield from item.models()
            elif not isinstance(item, ChunkEnd):
                yield item
    finally:
        if owned:
            stream.close()
