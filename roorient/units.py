"""Angle units.  Every angle inside roorient is in radians; conversion happens
only when a result is rendered.  Lengths are never converted: they stay in the
unit of the input (mm at model scale in the samples).

``cc`` is the centesimal second (1 gon = 100 c = 10 000 cc); ``mgon`` is 1e-3 gon.
``ANGLE_ALIASES`` maps other names (``degrees``, ``grad``, ``radians``, ...) to these;
``angle_unit`` gives the canonical name, which records print.
"""

from __future__ import annotations

import math

#: factor that turns radians into the unit
ANGLE_UNITS: dict[str, float] = {
    "rad": 1.0,
    "mrad": 1e3,
    "urad": 1e6,
    "gon": 200.0 / math.pi,
    "mgon": 200_000.0 / math.pi,
    "cc": 2_000_000.0 / math.pi,
    "deg": 180.0 / math.pi,
    "arcsec": 648_000.0 / math.pi,
}


#: other names of the angle units (lower case): the one table of aliases, for every place
#: an angle unit is read (``--angle-unit``, ``ROORIENT_ANGLE_UNIT``, config files, records).
#: Only unambiguous names: ``grad`` is the gon (400 to the circle), never the degree.
ANGLE_ALIASES: dict[str, str] = {
    "radian": "rad", "radians": "rad",
    "milliradian": "mrad", "milliradians": "mrad",
    "µrad": "urad", "μrad": "urad", "microradian": "urad", "microradians": "urad",
    "gons": "gon", "grad": "gon", "grads": "gon", "grade": "gon", "grades": "gon",
    "gradian": "gon", "gradians": "gon",
    "milligon": "mgon", "milligons": "mgon", "mgrad": "mgon",
    "deg": "deg", "degree": "deg", "degrees": "deg", "°": "deg",
    "arcsecond": "arcsec", "arcseconds": "arcsec", '"': "arcsec",
}

#: every accepted spelling, for help texts and messages
ANGLE_NAMES = (*ANGLE_UNITS, *(a for a in ANGLE_ALIASES if a not in ANGLE_UNITS))


def angle_unit(name: str) -> str:
    """The canonical name (a key of ``ANGLE_UNITS``) of an angle unit or alias, case
    and surrounding blanks ignored: ``degrees`` -> ``deg``, ``grad`` -> ``gon``;
    ``ValueError`` for an unknown unit."""
    key = str(name).strip()
    if key in ANGLE_UNITS:
        return key
    key = key.lower()
    if key in ANGLE_UNITS:
        return key
    if key in ANGLE_ALIASES:
        return ANGLE_ALIASES[key]
    raise ValueError(f"unknown angle unit {name!r}; expected one of {', '.join(ANGLE_UNITS)} "
                     "(or deg/degrees, grad, radians, ...)")


def angle_factor(unit: str) -> float:
    """Factor from radians to ``unit`` (a name or alias); ``ValueError`` for an unknown
    unit."""
    return ANGLE_UNITS[angle_unit(unit)]


#: length units a CSV header may name in brackets (``x [mm]``), as powers of ten of the
#: metre; other spellings of the micrometre are normalised by ``length_unit``
LENGTH_EXPONENTS: dict[str, int] = {
    "nm": -9, "µm": -6, "mm": -3, "cm": -2, "dm": -1, "m": 0, "km": 3,
}
_LENGTH_ALIASES = {"um": "µm", "μm": "µm", "micron": "µm", "microns": "µm",
                   "micrometre": "µm", "micrometer": "µm", "millimetre": "mm",
                   "millimeter": "mm", "metre": "m", "meter": "m"}


def length_unit(name: str) -> str:
    """A length unit's usual spelling (``um``, ``μm`` -> ``µm``); other text as it is
    (stripped: a unit the table does not know, such as ``px``, compares literally)."""
    text = name.strip()
    return _LENGTH_ALIASES.get(text, _LENGTH_ALIASES.get(text.lower(), text))


def length_shift(unit: str, target: str) -> int | None:
    """The power of ten that turns a length in ``unit`` into one in ``target`` (0: the
    same unit), or None when either is not a known length unit and they differ."""
    a, b = length_unit(unit), length_unit(target)
    if a == b:
        return 0
    if a in LENGTH_EXPONENTS and b in LENGTH_EXPONENTS:
        return LENGTH_EXPONENTS[a] - LENGTH_EXPONENTS[b]
    return None
