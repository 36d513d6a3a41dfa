"""The element sets of relative orientation: which five elements a model is solved for.

An ``ElementSet`` is data that the design matrix, the record and the report all
read (``AdjustOptions.elements`` names it; ``SolvedStack.elements`` carries it):

* ``DEPENDENT`` (the paper's, the default): the right projector alone moves,
  by db_y, db_z, dkappa, dphi, domega about a rotation centre (x_d, y_d, z_d),
  eq. (1) of ``roorient.model``; the base-centred elements are eq. (2).
* ``INDEPENDENT``: the base stays fixed along x and both projectors turn about
  their own projection centres, dkappa1, dphi1 the left (O' = (0, 0, 0)) and
  dkappa2, dphi2, domega2 the right (O'' = (b, 0, 0)), printed κ′, φ′, κ″, φ″, ω″.

Signs (roorient's axes: x along the base, z toward the nadir, p_y = right minus
left y): each projector's angle is the *same turn* of its bundle as the dependent
element of that name (dkappa: about +z, points beyond the centre to +y; dphi:
y (x - x_c)/z; domega: (z - z_c) + y^2/z, ``docs/conventions.md``).  A turn of the
left bundle moves the left ray, so its parallax has the opposite sign:

    p_y = -x dkappa1 - (x y / z) dphi1
          + (x - b) dkappa2 + y (x - b)/z dphi2 + (z + y^2/z) domega2          (1i)

The two sets span the same correction space: a rigid turn of the whole model
about O' (both bundles and the base) makes no parallax, and taking the left's
turn off both projectors that way gives the base-centred dependent elements

    db_y = -b dkappa1          db_z = b dphi1
    dkappa = dkappa2 - dkappa1   dphi = dphi2 - dphi1   domega = domega2       (2i)

(``to_dependent``, ``INDEPENDENT_TO_BASE``); for eq. (1)/(1i) this map is exact,
A_independent = A_base J.  Lengths in the model's unit, angles in radians.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from roorient.model import (
    ANGLES,
    ELEMENTS,
    base_centre,
    design_matrix,
    reference_scale,
    to_base_matrix,
)

#: the independent elements, in the order of the columns of A (eq. 1i)
INDEPENDENT_NAMES: tuple[str, ...] = ("dkappa1", "dphi1", "dkappa2", "dphi2", "domega2")


@dataclass(frozen=True)
class ElementSet:
    """Five elements of relative orientation and how eq. (1) is written in them.

    ``design(x, y, z, centre, base)`` is A (..., N, 5); ``to_base(centre, base)``
    the matrix T of ``base_x = T x`` (the elements about the projection centres,
    from which the ``corrections`` are minus); ``reference(x, y, z, p)`` the size
    each column would have on a layout that fills the model (undetermined elements,
    ``roorient.solve``).  ``centred``: the elements turn about a chosen rotation
    centre (``--centre``); else about the projection centres.
    """

    name: str
    names: tuple[str, ...]
    angles: frozenset[str]
    pretty: dict[str, str]
    projector: dict[str, str]
    centred: bool
    design: Callable[[np.ndarray, np.ndarray, np.ndarray, np.ndarray, Any], np.ndarray]
    to_base: Callable[[np.ndarray, Any], np.ndarray]
    reference: Callable[[np.ndarray, np.ndarray, np.ndarray, np.ndarray | None], np.ndarray]
    #: the report's words: the first column's head, the base-centred column's head, and
    #: the line above the corrections
    heading: str
    base_heading: str
    corrections_text: str

    def factors(self, angle_factor: float) -> np.ndarray:
        """Per element: ``angle_factor`` for an angle, 1 for a length."""
        return np.array([angle_factor if n in self.angles else 1.0 for n in self.names])


def independent_design_matrix(x: np.ndarray, y: np.ndarray, z: np.ndarray,
                              centre: np.ndarray | None, base: np.ndarray | float
                              ) -> np.ndarray:
    """Coefficients of eq. (1i) (dkappa1, dphi1, dkappa2, dphi2, domega2); the rotations
    are about the projection centres, so ``centre`` is not used.  Shape (..., N, 5)."""
    x = np.asarray(x, dtype=float)
    y = np.asarray(y, dtype=float)
    z = np.asarray(z, dtype=float)
    b = np.asarray(base, dtype=float)[..., None]
    a = np.empty(x.shape + (5,), dtype=float)
    a[..., 0] = -x
    a[..., 1] = -x * y / z
    a[..., 2] = x - b
    a[..., 3] = y * (x - b) / z
    a[..., 4] = z + y * y / z
    return a


def independent_to_base(base: np.ndarray | float) -> np.ndarray:
    """J of eq. (2i): base-centred dependent elements = J @ independent ones (..., 5, 5)."""
    b = np.asarray(base, dtype=float)
    j = np.zeros(b.shape + (5, 5), dtype=float)
    j[..., 0, 0] = -b
    j[..., 1, 1] = b
    j[..., 2, 0] = -1.0
    j[..., 2, 2] = 1.0
    j[..., 3, 1] = -1.0
    j[..., 3, 3] = 1.0
    j[..., 4, 4] = 1.0
    return j


def base_to_independent(base: np.ndarray | float) -> np.ndarray:
    """J^-1: independent elements from the base-centred dependent ones (..., 5, 5):
    dkappa1 = -db_y/b, dphi1 = db_z/b, dkappa2 = dkappa - db_y/b,
    dphi2 = dphi + db_z/b, domega2 = domega."""
    b = np.asarray(base, dtype=float)
    j = np.zeros(b.shape + (5, 5), dtype=float)
    j[..., 0, 0] = -1.0 / b
    j[..., 1, 1] = 1.0 / b
    j[..., 2, 0] = -1.0 / b
    j[..., 2, 2] = 1.0
    j[..., 3, 1] = 1.0 / b
    j[..., 3, 3] = 1.0
    j[..., 4, 4] = 1.0
    return j


def to_dependent(independent: np.ndarray, base: float) -> np.ndarray:
    """The base-centred dependent elements of eq. (2i) (first order)."""
    return independent_to_base(base) @ np.asarray(independent, float)


def to_independent(base_dependent: np.ndarray, base: float) -> np.ndarray:
    """The independent elements of base-centred dependent ones, eq. (2i) inverted."""
    return base_to_independent(base) @ np.asarray(base_dependent, float)


def _identity(centre: np.ndarray, base: np.ndarray) -> np.ndarray:
    b = np.asarray(base, dtype=float)
    return np.broadcast_to(np.eye(5), b.shape + (5, 5)).copy()


def _independent_reference(x: np.ndarray, y: np.ndarray, z: np.ndarray,
                           p: np.ndarray | None = None) -> np.ndarray:
    """Columns of eq. (1i) scale as L, L^2/Z, L, L^2/Z and Z + L^2/Z (times sqrt(sum p))."""
    dep = reference_scale(x, y, z, p)
    root = dep[..., 0]
    depth = np.abs(np.asarray(z, dtype=float)).mean(axis=-1)
    out = np.empty_like(dep)
    out[..., 0] = dep[..., 2]
    out[..., 1] = dep[..., 3]
    out[..., 2] = dep[..., 2]
    out[..., 3] = dep[..., 3]
    out[..., 4] = dep[..., 4] + root * depth
    return out


DEPENDENT = ElementSet(
    name="dependent", names=ELEMENTS, angles=ANGLES,
    pretty={"db_y": "db_y", "db_z": "db_z", "dkappa": "dκ", "dphi": "dφ", "domega": "dω"},
    projector=dict.fromkeys(ELEMENTS, "right"), centred=True,
    design=lambda x, y, z, centre, base: design_matrix(x, y, z, centre),
    to_base=to_base_matrix, reference=reference_scale,
    heading="right projector", base_heading="base-centred",
    corrections_text="corrections to set on the right projector = minus the base-centred "
    "elements:",
)

INDEPENDENT = ElementSet(
    name="independent", names=INDEPENDENT_NAMES, angles=frozenset(INDEPENDENT_NAMES),
    pretty={"dkappa1": "κ′", "dphi1": "φ′", "dkappa2": "κ″", "dphi2": "φ″",
            "domega2": "ω″"},
    projector={"dkappa1": "left", "dphi1": "left", "dkappa2": "right", "dphi2": "right",
               "domega2": "right"},
    centred=False, design=independent_design_matrix, to_base=_identity,
    reference=_independent_reference,
    heading="projector", base_heading="element",
    corrections_text="corrections to set on each projector (′ left, ″ right) = minus the "
    "elements:",
)

#: the element sets by name (``--elements``)
ELEMENT_SETS: dict[str, ElementSet] = {s.name: s for s in (DEPENDENT, INDEPENDENT)}


def element_set(name: str | ElementSet) -> ElementSet:
    """The element set called ``name`` ('dependent', 'independent'), or ``name`` itself."""
    if isinstance(name, ElementSet):
        return name
    try:
        return ELEMENT_SETS[name]
    except KeyError:
        raise ValueError(f"unknown elements {name!r}; expected "
                         f"{' or '.join(ELEMENT_SETS)}") from None


def projection_centres(base: np.ndarray) -> np.ndarray:
    """The right projection centre (b, 0, 0) of every model: the record's centre of an
    element set that turns about the projection centres (the left's is the origin)."""
    return base_centre(base)
