"""The inputs of ``roorient adjust``: files, directories, glob patterns, '-', manifests.

* ``-`` reads stdin (once);
* an existing file is read as it is; a ``.yaml``/``.yml`` file is a strip
  manifest (``roorient.io.manifest``);
* a directory means its ``*.csv`` files (not recursive), in sorted order;
* anything else containing ``*``, ``?`` or ``[`` is a glob pattern (``**``
  recurses), matched in sorted order;
* a directory without CSV files or a pattern that matches nothing is a
  usage error (exit 2).

A file that cannot be read at all (no header, binary, missing) stops the
batch with exit code 2 and leaves an ``-o`` target untouched, as for a single
file (the contract of "Exit codes"); a bad *model* only fails that model.
"""

from __future__ import annotations

import glob
import os
import sys
from collections.abc import Iterator
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

import click
import numpy as np

from roorient.io.fast import CHUNK_END, ChunkEnd, ParsedBlock
from roorient.io.manifest import ManifestEntry, is_manifest, read_manifest
from roorient.io.parallax import ParsedModel, read_models

GLOB_CHARS = set("*?[")


@dataclass(frozen=True)
class Source:
    """One input file (or stdin), with the manifest entry that listed it."""

    path: str  # "-" for stdin
    entry: ManifestEntry | None = None


def expand(args: tuple[str, ...], warnings: list[str] | None = None) -> list[Source]:
    """The input files named by the command line, in order.

    A ``**`` pattern walks the tree once by real path (``_glob``): a symlink
    loop is reported in ``warnings`` and not followed again, and a file reached
    twice (by a link) is read once.
    """
    if warnings is None:
        warnings = []
    out: list[Source] = []
    for arg in args:
        if arg == "-":
            out.append(Source("-"))
            continue
        p = Path(arg)
        before = len(warnings)
        if p.is_dir():
            files = _files(sorted(str(f) for f in p.iterdir() if f.suffix.lower() == ".csv"),
                           warnings)
            if not files:
                raise click.UsageError(f"{arg}: directory holds no *.csv file"
                                       f"{_dangling(warnings, before)}; expected a "
                                       "folder of parallax CSV files")
            out.extend(Source(f) for f in files)
        elif p.exists() or not (GLOB_CHARS & set(arg)):
            if is_manifest(arg) and p.exists():
                manifest = read_manifest(arg)
                out.extend(Source(str(e.file), e) for e in manifest.entries)
            else:
                out.append(Source(arg))
        else:
            files = _glob(arg, warnings)
            if not files:
                raise click.UsageError(f"{arg}: no file matches this pattern"
                                       f"{_dangling(warnings, before)}")
            out.extend(Source(f) for f in files)
    return out


def with_defaults(sources: list[Source], base: float | None, height: float | None
                  ) -> list[Source]:
    """Sources with a base/height from the environment or a config file: below a manifest
    entry's own value, above the file's own (flag > entry > environment > config > file)."""
    if base is None and height is None:
        return sources
    out = []
    for src in sources:
        e = src.entry or ManifestEntry(file=Path(src.path))
        e = replace(e, base=e.base if e.base is not None else base,
                    height=e.height if e.height is not None else height)
        out.append(replace(src, entry=e))
    return out


def _glob(pattern: str, warnings: list[str]) -> list[str]:
    """The files a pattern matches, each real file once, symlink loops reported."""
    if "**" not in pattern:
        return _files(sorted(glob.glob(pattern)), warnings)
    head, _, tail = pattern.partition("**")
    root = head.rstrip("/") or ("/" if head.startswith("/") else ".")
    rest = tail.lstrip("/") or "*"
    matches: list[str] = []
    seen_dirs: set[str] = set()
    stack = sorted((r for r in glob.glob(root) if os.path.isdir(r)), reverse=True) \
        if GLOB_CHARS & set(root) else [root]
    while stack:
        folder = stack.pop()
        real = os.path.realpath(folder)
        if real in seen_dirs:
            warnings.append(f"{folder}: a symbolic link back to {real} (a loop or a second "
                            "way into the same folder); not followed again")
            continue
        seen_dirs.add(real)
        found = glob.glob(rest) if folder == "." else \
            glob.glob(os.path.join(glob.escape(folder), rest))
        matches.extend(_files(found, warnings))
        try:
            children = sorted(os.scandir(folder), key=lambda d: d.name, reverse=True)
        except OSError:
            continue
        stack.extend(os.path.join(folder, d.name) if folder != "." else d.name
                     for d in children if not d.name.startswith(".") and _is_dir(d))
    return _unique(sorted(matches))


def _files(paths: list[str], warnings: list[str]) -> list[str]:
    """The paths that are files; a symbolic link to nothing is a warning, not silence
    (the folder or pattern meant it, and it cannot be read)."""
    out = []
    for f in paths:
        if Path(f).is_file():
            out.append(f)
        elif os.path.islink(f) and not os.path.exists(f):
            try:
                target = os.readlink(f)
            except OSError:
                target = "?"
            warnings.append(f"{f}: a symbolic link to {target}, which does not exist; "
                            "skipped")
    return out


def _dangling(warnings: list[str], before: int) -> str:
    """" (only N symbolic links to nothing)" for an error, when ``_files`` skipped some."""
    n = sum("which does not exist; skipped" in w for w in warnings[before:])
    return f" (only {n} symbolic link{'' if n == 1 else 's'} to nothing)" if n else ""


def _is_dir(entry: os.DirEntry[str]) -> bool:
    try:
        return entry.is_dir()
    except OSError:
        return False


def _unique(files: list[str]) -> list[str]:
    """Each real file once, in the given order."""
    seen: set[str] = set()
    out = []
    for f in files:
        real = os.path.realpath(f)
        if real not in seen:
            seen.add(real)
            out.append(f)
    return out


def items(sources: list[Source], warnings: list[str]) -> Iterator[Any]:
    """Blocks and models of every source, in order (see ``roorient.adjustment.stream``).

    With several files (a folder, a glob, a manifest) the reader's marks of the end of a
    carefully read piece are left out: they let standard input's records out without
    waiting for more input, and between files they would make every small file a chunk
    of its own (a stack of one model, its record template built for it alone).  The
    models of a folder of one-model files are then stacked as those of one file are.
    When a later file cannot be read, the mark is given first, so that the models
    before it are written (as a complete document) before the error stops the run."""
    merge = len(sources) > 1
    held = False  # a mark left out since the last one given
    for src in sources:
        mark = len(warnings)
        try:
            for item in _one(src, warnings):
                if merge and src.path != "-" and isinstance(item, ChunkEnd):
                    held = True
                    continue
                yield item
        except Exception:
            if held:  # the models before this file, with their warnings, not this file's
                late = warnings[mark:]
                del warnings[mark:]
                yield CHUNK_END
                warnings.extend(late)
            raise


def _one(src: Source, warnings: list[str]) -> Iterator[Any]:
    if src.path == "-":
        stream = read_models(sys.stdin.buffer, name="<stdin>", warnings=warnings, blocks=True)
    else:
        stream = read_models(src.path, warnings=warnings, blocks=True)
    e = src.entry
    if e is None:
        yield from stream
        return
    if e.model is None:
        for item in stream:
            yield _override(item, e)
        return
    models = [m for item in stream for m in _flat(item)]
    chosen = [m for m in models if m.name == e.model]
    if not chosen and len(models) == 1:
        chosen = [replace(models[0], name=e.model)]
    if not chosen:
        found = ", ".join(sorted({m.name for m in models})[:5])
        yield _failed(e.model, str(e.file), f"model '{e.model}' is not in the file (listed in "
                      f"the manifest at line {e.line}); found {found}", None)
        return
    for m in chosen:
        yield _override(m, e)


def _flat(item: Any) -> Iterator[ParsedModel]:
    if isinstance(item, ParsedModel):
        yield item
    elif isinstance(item, ParsedBlock):
        yield from item.models()


def _override(item: Any, e: ManifestEntry) -> Any:
    """The manifest's base/height take precedence over the file's."""
    if not isinstance(item, (ParsedModel, ParsedBlock)):
        return item  # the reader's CHUNK_END marker
    if isinstance(item, ParsedModel):
        if e.base is not None:
            item = replace(item, base=e.base)
        if e.height is not None:
            item = replace(item, height=e.height)
        return item
    if e.base is not None:
        item = replace(item, base=None, base_meta=e.base)
    if e.height is not None:
        item = replace(item, height=e.height)
    return item


def _failed(name: str, source: str, message: str, line: int | None) -> ParsedModel:
    empty = np.empty(0)
    return ParsedModel(name=name, source=source, points=(), x=empty, y=empty, z=None,
                       py=empty, error=message, error_line=line)
