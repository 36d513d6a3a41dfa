"""Limits on the YAML files roorient reads (config files, strip manifests, camera
files), and ``compose_file``, the one reader of the YAML input files.

``yaml.safe_load`` refuses Python tags, but it keeps aliases shared: a 700-byte
file of nested aliases stands for 9**9 nodes, and anything that walks or formats
the value (a ``repr`` in an error message) expands them.  Deep nesting makes
PyYAML's recursive composer raise RecursionError.  So, before composing, the
event stream (read by PyYAML's iterative parser) is checked:

* an alias (``*name``) is refused: roorient's files have no use for them;
* nesting deeper than ``MAX_DEPTH`` lists/mappings is refused;
* more than ``MAX_NODES`` nodes are refused.

Before any of that, a file over ``MAX_BYTES`` (4 MiB; roorient's YAML files are a few
kB) is refused unparsed (``read_text``): PyYAML takes about a second and 5 MB of memory
per MB of YAML.

``short(value)`` is the one way a YAML value reaches an error message: at most
``SHORT`` characters, and a list or mapping is named by its kind, never printed.
"""

from __future__ import annotations

import os
from collections.abc import Iterable
from typing import Any

#: the largest YAML file (camera file, config, manifest) read, in bytes
MAX_BYTES = 4 << 20
MAX_DEPTH = 50
MAX_NODES = 1_000_000
SHORT = 40


class YamlLimit(Exception):
    """A YAML document over a limit; ``line`` is 1-based or None."""

    def __init__(self, message: str, line: int | None) -> None:
        super().__init__(message)
        self.message = message
        self.line = line


def check(events: Iterable[Any]) -> None:
    """Raise ``YamlLimit`` for an alias, too deep a nesting or too many nodes.

    ``events`` is ``yaml.parse(text, Loader=yaml.SafeLoader)`` (the caller imports
    yaml: this module does not); a syntax error is raised by it as YAMLError.
    """
    depth = 0
    nodes = 0
    for event in events:
        kind = type(event).__name__
        line = event.start_mark.line + 1 if event.start_mark is not None else None
        if kind == "AliasEvent":
            raise YamlLimit(f"found an alias *{str(event.anchor)[:SHORT]}; expected plain values "
                            "(aliases are not allowed)", line)
        if kind in ("SequenceStartEvent", "MappingStartEvent"):
            depth += 1
            nodes += 1
            if depth > MAX_DEPTH:
                raise YamlLimit(f"found lists or mappings nested more than {MAX_DEPTH} deep; "
                                "expected a flat file of settings", line)
        elif kind in ("SequenceEndEvent", "MappingEndEvent"):
            depth -= 1
        elif kind == "ScalarEvent":
            nodes += 1
        if nodes > MAX_NODES:
            raise YamlLimit(f"found more than {MAX_NODES} values; expected a smaller file", line)


def read_text(path: Any) -> str:
    """The text of a YAML file, read as UTF-8, at most ``MAX_BYTES`` of it: a bigger file
    raises ``YamlLimit`` before it is parsed (or read whole).  ``OSError`` and
    ``UnicodeDecodeError`` are the caller's to word."""
    with open(path, "rb") as fh:
        data = fh.read(MAX_BYTES + 1)
        if len(data) > MAX_BYTES:
            size = os.fstat(fh.fileno()).st_size
            what = f"{size} bytes" if size > MAX_BYTES else f"over {MAX_BYTES} bytes"
            raise YamlLimit(f"the file is {what}; expected a YAML file of at most {MAX_BYTES} "
                            f"bytes ({MAX_BYTES / 2 ** 20:g} MiB)", None)
    return data.decode("utf-8")


def short(value: Any) -> str:
    """A bounded description of a YAML value for an error message."""
    if isinstance(value, (list, tuple)):
        return "a YAML list"
    if isinstance(value, dict):
        return "a YAML mapping"
    if value is None:
        return "empty (null)"
    try:
        text = repr(value)
    except ValueError:  # an int over Python's digit limit
        text = "a number of too many digits"
    if len(text) > SHORT:
        text = text[: SHORT - 5] + "...'" if text.startswith("'") else text[: SHORT - 3] + "..."
    return text


def compose_file(path: Any, what: str) -> Any:
    """The YAML node tree of the file at ``path`` (None for an empty document), read as
    UTF-8 and checked by ``check``; the document must also load with ``yaml.safe_load``.
    Every failure is an ``InputError`` naming the file (and the line where YAML knows it);
    ``what`` says what the file should be ("a YAML camera file").  The one reader of the
    YAML input files (camera files, strip manifests)."""
    import yaml  # only when such a file is read

    from roorient.errors import InputError

    label = str(path)
    try:
        text = read_text(path)
    except YamlLimit as exc:
        raise InputError(exc.message, source=label) from None
    except FileNotFoundError:
        raise InputError("no such file", source=label) from None
    except UnicodeDecodeError:
        raise InputError(f"is not UTF-8 text; expected {what}", source=label) from None
    except IsADirectoryError:
        raise InputError(f"is a directory; expected {what}", source=label) from None
    except OSError as exc:
        raise InputError(f"cannot read the file: {exc.strerror}", source=label) from None
    try:
        check(yaml.parse(text, Loader=yaml.SafeLoader))  # aliases, depth, size
        root = yaml.compose(text, Loader=yaml.SafeLoader)
        yaml.safe_load(text)  # the same document, to reject what safe_load rejects
    except YamlLimit as exc:
        raise InputError(exc.message, source=label, line=exc.line) from None
    except ValueError:  # PyYAML's int() of a number over Python's digit limit
        raise InputError(f"found a number of too many digits; expected {what}",
                         source=label) from None
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        problem = getattr(exc, "problem", None) or str(exc).splitlines()[0]
        raise InputError(f"not valid YAML: {problem}", source=label,
                         line=mark.line + 1 if mark is not None else None) from None
    return root
