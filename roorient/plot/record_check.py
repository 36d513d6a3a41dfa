"""Checking an adjust record read from a JSON file against the shipped schema.

``roorient plot`` draws records that anyone may have written or edited.  Before a
record is drawn, ``problem(rec)`` checks it against ``roorient/schemas/adjust-record.json``
(the same file the tests check roorient's own output with, by jsonschema) and
returns the first violation as ``"residuals[3].v is a string; expected a number"``,
or None.  This is a small interpreter of the JSON Schema keywords the shipped schema
uses (type, const, enum, required, properties, additionalProperties, items, minItems,
maxItems, minimum, maximum, exclusiveMinimum, $ref, allOf, oneOf, if/then/else): the
library depends on numpy only.  It descends only where the schema does, so its
recursion is bounded by the schema, never by the data.

``PLOT_RULES`` adds what plot reads beyond the schema: the optional ``x``, ``y``,
``z`` of a residual or rejected entry must be numbers (or null).
"""

from __future__ import annotations

from functools import lru_cache
from typing import Any

_TYPES: dict[str, tuple[type, ...]] = {
    "object": (dict,), "array": (list,), "string": (str,), "boolean": (bool,),
    "number": (int, float), "integer": (int,), "null": (type(None),),
}


def _kind(value: Any) -> str:
    if value is None:
        return "null"
    if isinstance(value, bool):
        return "a boolean"
    if isinstance(value, (int, float)):
        return "a number"
    if isinstance(value, str):
        return "a string"
    if isinstance(value, list):
        return "a list"
    return "an object"


def _is(value: Any, name: str) -> bool:
    if name in ("number", "integer") and isinstance(value, bool):
        return False
    if name == "integer" and isinstance(value, float):
        return value.is_integer()
    return isinstance(value, _TYPES[name])


@lru_cache(maxsize=1)
def _schema() -> dict[str, Any]:
    from roorient.result import record_schema

    return record_schema()


def _resolve(ref: str, root: dict[str, Any]) -> dict[str, Any]:
    node: Any = root
    for part in ref.lstrip("#/").split("/"):
        node = node[part]
    return node


def _check(value: Any, schema: dict[str, Any], path: str, root: dict[str, Any]) -> str | None:
    if "$ref" in schema:
        found = _check(value, _resolve(schema["$ref"], root), path, root)
        if found:
            return found
    if "type" in schema:
        names = schema["type"] if isinstance(schema["type"], list) else [schema["type"]]
        if not any(_is(value, n) for n in names):
            want = " or ".join("null" if n == "null" else f"a {n}" if n[0] not in "aeiou"
                               else f"an {n}" for n in names)
            return f"{path} is {_kind(value)}; expected {want}"
    if "const" in schema and value != schema["const"]:
        return f"{path} is not {schema['const']!r}"
    if "enum" in schema and not any(value == e and type(value) is type(e)
                                    for e in schema["enum"]):
        shown = ", ".join("null" if e is None else str(e) for e in schema["enum"])
        return f"{path} is not one of {shown}"
    if _is(value, "number"):
        if "minimum" in schema and value < schema["minimum"]:
            return f"{path} is below {schema['minimum']}"
        if "maximum" in schema and value > schema["maximum"]:
            return f"{path} is above {schema['maximum']}"
        if "exclusiveMinimum" in schema and value <= schema["exclusiveMinimum"]:
            return f"{path} is not above {schema['exclusiveMinimum']}"
    if isinstance(value, dict):
        for key in schema.get("required", ()):
            if key not in value:
                return f"{path} has no '{key}'"
        props = schema.get("properties", {})
        extra = schema.get("additionalProperties")
        for key, sub in value.items():
            sub_schema = props.get(key, extra if isinstance(extra, dict) else None)
            if sub_schema is not None:
                found = _check(sub, sub_schema, f"{path}.{key}" if path else key, root)
                if found:
                    return found
    if isinstance(value, list):
        if "minItems" in schema and len(value) < schema["minItems"]:
            return f"{path} has {len(value)} items; expected at least {schema['minItems']}"
        if "maxItems" in schema and len(value) > schema["maxItems"]:
            return f"{path} has {len(value)} items; expected at most {schema['maxItems']}"
        if "items" in schema:
            for i, item in enumerate(value):
                found = _check(item, schema["items"], f"{path}[{i}]", root)
                if found:
                    return found
    for sub in schema.get("allOf", ()):
        found = _check(value, sub, path, root)
        if found:
            return found
    if "oneOf" in schema:
        results = [_check(value, sub, path, root) for sub in schema["oneOf"]]
        if sum(r is None for r in results) != 1:
            return next((r for r in results if r), f"{path} matches more than one form")
    if "if" in schema and _check(value, schema["if"], path, root) is None:
        if "then" in schema:
            return _check(value, schema["then"], path, root)
    elif "if" in schema and "else" in schema:
        return _check(value, schema["else"], path, root)
    return None


def _plot_rules(rec: dict[str, Any]) -> str | None:
    for key in ("residuals", "rejected"):
        for i, entry in enumerate(rec.get(key) or ()):
            for c in ("x", "y", "z"):
                if isinstance(entry, dict) and entry.get(c) is not None \
                        and not _is(entry[c], "number"):
                    return f"{key}[{i}].{c} is {_kind(entry[c])}; expected a number"
    return None


def problem(rec: Any, schema: dict[str, Any] | None = None) -> str | None:
    """The first way ``rec`` breaks the adjust record schema (or plot's rules), or None."""
    root = schema if schema is not None else _schema()
    found = _check(rec, root, "", root)
    if found is None and isinstance(rec, dict):
        found = _plot_rules(rec)
    if found and found.startswith(" is"):
        found = "the record" + found
    return found


#: the fields of a design --sweep step that Figure 2 reads (t required, the rest number/null)
SWEEP_STEP = ("t", "a_bz", "a_kappa", "a_phi", "a_omega")


def sweep_problem(doc: Any) -> str | None:
    """The first way a roorient/sweep/1 document breaks what Figure 2 reads, or None."""
    steps = doc.get("steps") if isinstance(doc, dict) else None
    if not isinstance(steps, list) or not steps:
        return "steps is not a non-empty list"
    for i, step in enumerate(steps):
        if not isinstance(step, dict):
            return f"steps[{i}] is {_kind(step)}; expected an object"
        for key in SWEEP_STEP:
            value = step.get(key)
            if key == "t" and value is None:
                return f"steps[{i}] has no 't'"
            if value is not None and not _is(value, "number"):
                return f"steps[{i}].{key} is {_kind(value)}; expected a number"
    extremes = doc.get("extremes")
    if extremes is not None and not isinstance(extremes, dict):
        return f"extremes is {_kind(extremes)}; expected an object"
    return None
