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
safe loader, for the line numbers).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from roorient.errors import InputError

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


def _number(node: Any, key: str, label: str) -> float:
    value = node.value
    line = node.start_mark.line + 1
    try:
        if node.tag.endswith((":bool", ":null")):
            raise ValueError
        f = float(str(value).strip())
    except ValueError:
        raise InputError(f"'{key}' is {value!r}; expected a positive number", source=label,
                         line=line) from None
    if not math.isfinite(f) or f <= 0:
        raise InputError(f"'{key}' is {value!r}; expected a positive number", source=label,
                         line=line)
    return f


def _mapping(node: Any, what: str, label: str) -> dict[str, Any]:
    import yaml

    if not isinstance(node, yaml.MappingNode):
        raise InputError(f"{what} is not a mapping; expected 'key: value' lines", source=label,
                         line=node.start_mark.line + 1)
    out: dict[str, Any] = {}
    for k, v in node.value:
        out[str(k.value)] = v
    return out


def read_manifest(path: str | Path) -> Manifest:
    """Read and check a strip manifest; raises ``InputError`` naming file and line."""
    import yaml

    p = Path(path)
    label = str(path)
    try:
        text = p.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise InputError("no such file", source=label) from None
    except UnicodeDecodeError:
        raise InputError("is not UTF-8 text; expected a YAML strip manifest",
                         source=label) from None
    except OSError as exc:
        raise InputError(f"cannot read the file: {exc.strerror}", source=label) from None
    try:
        root = yaml.compose(text, Loader=yaml.SafeLoader)
        yaml.safe_load(text)  # the same document, to reject what safe_load rejects
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        problem = getattr(exc, "problem", None) or str(exc).splitlines()[0]
        raise InputError(f"not valid YAML: {problem}", source=label,
                         line=mark.line + 1 if mark is not None else None) from None
    if root is None:
        raise InputError("the manifest is empty; expected a 'models:' list", source=label)
    top = _mapping(root, "the manifest", label)
    for key, node in top.items():
        if key not in ("strip", "defaults", "models"):
            raise InputError(f"unknown key '{key}'; expected strip, defaults or models",
                             source=label, line=node.start_mark.line + 1)
    strip = str(top["strip"].value) if "strip" in top else None
    defaults: dict[str, float] = {}
    if "defaults" in top:
        for key, node in _mapping(top["defaults"], "'defaults'", label).items():
            if key not in DEFAULT_KEYS:
                raise InputError(f"unknown key '{key}' in defaults; expected base or height",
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
                raise InputError(f"unknown key '{key}' in a models entry; expected "
                                 f"{', '.join(ENTRY_KEYS)}", source=label,
                                 line=v.start_mark.line + 1)
        if "file" not in fields or not isinstance(fields["file"], yaml.ScalarNode) \
                or not str(fields["file"].value).strip():
            raise InputError("a models entry has no 'file'; expected 'file: NAME.csv'",
                             source=label, line=line)
        f = Path(str(fields["file"].value).strip())
        if not f.is_absolute():
            f = folder / f
        model = str(fields["model"].value) if "model" in fields else None
        base = _number(fields["base"], "base", label) if "base" in fields \
            else defaults.get("base")
        height = _number(fields["height"], "height", label) if "height" in fields \
            else defaults.get("height")
        entries.append(ManifestEntry(f, model, base, height, line))
    return Manifest(p, strip, tuple(entries))
