"""Plausibility checks of an adjusted model: the mistakes that otherwise pass
silently (issue 12).  Each gives one line, written into the record's
``warnings`` and on stderr by the command line.

* Elements far outside the linear range of eq. (1): eq. (1) is the first-order
  parallax of small rotations and base shifts.  An angle above
  ``LINEAR_ANGLE`` = 0.05 rad (2.9 degrees) or a base-centred shift above
  ``LINEAR_SHIFT`` = 5 % of the base is no small correction: most likely the
  parallaxes are in another unit than x, y, z (p_y in µm with x, y, z in mm
  gives elements 1000 times too large).
* sigma0 far from what a sigma column implies: with a sigma column the weights
  are 1/sigma², so m0 is a ratio near 1 and the natural a priori sigma0 is 1.
  An a priori sigma0 with m0/sigma0 above ``SIGMA_RATIO`` = 10 or below
  1/``SIGMA_RATIO`` is most likely a length given where a ratio was meant, when
  sigma0 itself is far from 1 (outside 1/sqrt(10) .. sqrt(10)); with sigma0 = 1
  a large ratio is the data's (a blunder, wrong sigmas) and the global test says so.
  Without an a priori sigma0, an m0 more than ``SIGMA_RATIO`` times off 1 with a
  sigma column means sigmas in another unit than p_y (the untested verdict cannot
  show it).
* settings given but not used (a height for a model with a z column): the notes
  that ``roorient.adjustment.prepare`` left in ``PreparedStack.notes``, first.
"""

from __future__ import annotations

import numpy as np

from roorient.adjustment.stacks import SolvedStack

LINEAR_ANGLE = 0.05
LINEAR_SHIFT = 0.05
SIGMA_RATIO = 10.0


def model_checks(st: SolvedStack) -> list[tuple[str, ...]]:
    """The plausibility warnings of every model of ``st`` (empty tuples for most)."""
    g = len(st)
    out: list[tuple[str, ...]] = [()] * g
    x = st.base_x
    names = st.elements.names
    lengths = np.array([n not in st.elements.angles for n in names])
    limit = np.where(lengths, LINEAR_SHIFT, LINEAR_ANGLE)
    with np.errstate(invalid="ignore"):
        # a shift as a fraction of the base, an angle in radians
        size = np.abs(x) / np.where(lengths, st.prepared.base[:, None], 1.0)
        linear = np.any(size > limit, axis=1)
        ratio = st.m0 / st.sigma0
        sigma_col = np.array([w == "sigma" for w in st.prepared.weightings])
        # a sigma0 that is itself far from 1 (a sigma column means weights 1/sigma^2, so
        # sigma0 = 1): with sigma0 = 1 a large m0/sigma0 is the data's, not a mix-up
        far = (st.sigma0 > SIGMA_RATIO ** 0.5) | (st.sigma0 < SIGMA_RATIO ** -0.5)
        off = (st.a_priori & sigma_col & np.isfinite(ratio) & far
               & ((ratio > SIGMA_RATIO) | (ratio < 1.0 / SIGMA_RATIO)))
    # a sigma column without an a priori sigma0: m0 is a ratio that should be near 1; ten
    # times off is a sigma column in another unit (the default verdict, untested, cannot
    # say so); a blunder alone (blunder20: m0 = 3.39) stays below that
    untested = np.zeros(g, dtype=bool)
    if not st.a_priori and st.redundancy >= 1:
        with np.errstate(invalid="ignore"):
            untested = sigma_col & np.isfinite(st.m0) & (
                (st.m0 > SIGMA_RATIO) | (st.m0 < 1.0 / SIGMA_RATIO))
    for i in np.flatnonzero(linear | off | untested).tolist():
        notes = list(st.prepared.notes_of(i))
        if linear[i]:
            k = int(np.argmax(size[i] / limit))
            what = f"|{names[k]}| = {size[i, k]:.3g} {'b' if lengths[k] else 'rad'}"
            notes.append(f"elements far outside the linear range of eq. (1) ({what}): "
                         "are p_y and x, y, z in the same unit?")
        if off[i]:
            notes.append(f"sigma0 = {float(st.sigma0[i]):.4g} with a sigma column gives "
                         f"m0/sigma0 = {float(ratio[i]):.3g}: with a sigma column the "
                         "weights are 1/sigma^2, so sigma0 should be about 1")
        if untested[i]:
            notes.append(f"m0 = {float(st.m0[i]):.3g} times the sigmas (a sigma column "
                         "makes m0 a ratio near 1): is the sigma column in the unit of "
                         "p_y? give --sigma0 1 to test the model")
        out[i] = tuple(notes)
    if st.prepared.notes is not None:
        for i in np.flatnonzero(~(linear | off | untested)).tolist():
            out[i] = st.prepared.notes_of(i)
    return out


def model_warnings(st: SolvedStack) -> list[tuple[str, ...]]:
    """The record's ``warnings`` of every model: the stack's own, then the checks."""
    return [st.warnings + extra for extra in model_checks(st)]
