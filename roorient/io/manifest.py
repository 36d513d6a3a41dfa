"""Strip manifests: a YAML file listing the models of a strip with their files.

Format (see the README, "Strips and batches")::

    strip: 1994-07 block A, strip 3     # optional, a name
    defaults:                           # optional, strip-wide
      base: 90.0                        #   base b (length unit of the files)
      height: 152.0                     #   model height z for files without z
    models:
      - file: m01.csv                   # relative to the manifest's folder
        base: 88.5                      # optional, this model's base
      - file: m02.csv
        model: M02                      # optional: take only this model of the file
        height: 150.0                   #   (a file of one model gets this name)

Precedence, highest first: command-line ``--base``/``--height`` > the entry's
``base``/``height`` > ``defaults`` > the file's own ``# base:`` line or base
column.  Numbers are coerced here (PyYAML reads ``1e2`` as a string); a
bad value is an ``InputError`` naming the manifest, the line and the key.
The file is read with ``yaml.safe_load`` semantics (``yaml.compose`` with the
safe loader, for the line numbers), after ``roorient.io.yaml_guard.check`` (no
aliases, bounded nesting and size); ``strip``, ``file`` and ``model`` must be
plain values (a list or null is refused with the line).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from roorient.errors import InputError
from roorient.io.yaml_guard import compose_file, short

SUFFIXES = (".yaml", ".yml")
ENTRY_KEYS = ("file", "model", "base", "height")
DEFAULT_KEYS = ("base", "height")


@dataclass(frozen=True)
class ManifestEntry:
    """One model (or all models of one file) of a strip."""

    file: Path
    model: str | None = None
    base: float | None = None
    height: float | None = None
    line: int | None = None


@dataclass(frozen=True)
class Manifest:
    path: Path
    strip: str | None
    entries: tuple[ManifestEntry, ...]


def is_manifest(path: str) -> bool:
    return Path(path).suffix.lower() in SUFFIXES


def _scalar(node: Any, key: str, label: str, expected: str) -> str:
    """The text of a scalar node; a list, a mapping or null is an ``InputError``."""
    import yaml

    line = node.start_mark.line + 1
    if isinstance(node, yaml.SequenceNode):
        found = "a YAML list"
    elif isinstance(node, yaml.MappingNode):
        found = "a YAML mapping"
    elif node.tag.endswith(":null"):
        found = "empty (null)"
    else:
        return str(node.value)
    raise InputError(f"'{key}' is {found}; expected {expected}", source=label, line=line)


def _number(node: Any, key: str, label: str) -> float:
    value = _scalar(node, key, label, "a positive number")
    line = node.start_mark.line + 1
    try:
        if node.tag.endswith(":bool"):
            raise ValueError
        f = float(value.strip())
    except ValueError:
        f = math.nan
    if not math.isfinite(f) or f <= 0:
        raise InputError(f"'{key}' is {short(value)}; expected a positive number",
                         source=label, line=line)
    return f


def _mapping(node: Any, what: str, label: str) -> dict[str, Any]:
    import yaml

    if not isinstance(node, yaml.MappingNode):
        raise InputError(f"{what} is not a mapping; expected 'key: value' lines", source=label,
                         line=node.start_mark.line + 1)
    out: dict[str, Any] = {}
    for k, v in node.value:
        if not isinstance(k, yaml.ScalarNode):
            raise InputError(f"{what} has a key that is not a name; expected 'key: value' "
                             "lines", source=label, line=k.start_mark.line + 1)
        out[str(k.value)] = v
    return out


def read_manifest(path: str | Path) -> Manifest:
    """Read and check a strip manifest; raises ``InputError`` naming file and line."""
    import yaml

    p = Path(path)
    label = str(path)
    root = compose_file(path, "a YAML strip manifest")
    if root is None:
        raise InputError("the manifest is empty; expected a 'models:' list", source=label)
    top = _mapping(root, "the manifest", label)
    for key, node in top.items():
        if key not in ("strip", "defaults", "models"):
            raise InputError(f"unknown key {short(key)}; expected strip, defaults or models",
                             source=label, line=node.start_mark.line + 1)
    strip = _scalar(top["strip"], "strip", label, "a name") if "strip" in top else None
    defaults: dict[str, float] = {}
    if "defaults" in top:
        for key, node in _mapping(top["defaults"], "'defaults'", label).items():
            if key not in DEFAULT_KEYS:
                raise InputError(f"unknown key {short(key)} in defaults; expected base or "
                                 "height",
                                 source=label, line=node.start_mark.line + 1)
            defaults[key] = _number(node, key, label)
    if "models" not in top:
        raise InputError("no 'models:' list; expected a list of '- file: ...' entries",
                         source=label, line=root.start_mark.line + 1)
    models = top["models"]
    if not isinstance(models, yaml.SequenceNode) or not models.value:
        raise InputError("'models' is not a list of entries; expected '- file: ...' lines",
                         source=label, line=models.start_mark.line + 1)
    folder = p.parent
    entries = []
    for node in models.value:
        line = node.start_mark.line + 1
        if isinstance(node, yaml.ScalarNode):
            fields: dict[str, Any] = {"file": node}
        else:
            fields = _mapping(node, "a models entry", label)
        for key, v in fields.items():
            if key not in ENTRY_KEYS:
                raise InputError(f"unknown key {short(key)} in a models entry; expected "
                                 f"{', '.join(ENTRY_KEYS)}", source=label,
                                 line=v.start_mark.line + 1)
        if "file" not in fields or not isinstance(fields["file"], yaml.ScalarNode) \
                or not str(fields["file"].value).strip():
            raise InputError("a models entry has no 'file'; expected 'file: NAME.csv'",
                             source=label, line=line)
        f = Path(str(fields["file"].value).strip())
        if not f.is_absolute():
            f = folder / f
        model = _scalar(fields["model"], "model", label, "a model id such as 'M02'") \
            if "model" in fields else None
        base = _number(fields["base"], "base", label) if "base" in fields \
            else defaults.get("base")
        height = _number(fields["height"], "height", label) if "height" in fields \
            else defaults.get("height")
        entries.append(ManifestEntry(f, model, base, height, line))
    return Manifest(p, strip, tuple(entries))
