"""The usual slips of ground control, checked when a fit is far worse than its sigmas
allow (docs/strips.md, "Control that does not fit").

When the similarity's m0 is more than ``FAR`` times the sigma0 the control's sigmas imply
(``--sigma0``, else 1 when the control has sx, sy, sz), or always when there is no
sigma0 to judge by (unit weights), the fit is repeated with the control changed by each
of the usual slips:

* X and Y swapped: a left-handed survey system with X north, Y east (read it with
  ``--control-axes NEU``).  Every mirror of one axis differs from this one by a rotation,
  which the similarity absorbs, so one of them stands for all: the message names them
  together.  Z down (heights negated) is told apart from it by the tilt it needs: a slip
  whose fit turns the model's Z axis more than 90 degrees from the object's is not
  taken (the photographs look down in both systems);
* heights in feet with X, Y in metres, and heights in metres with X, Y in feet (a
  common scale of all three coordinates is absorbed by the scale, so only a mixed one
  shows).

A slip whose fit has an m0 at least ``BETTER`` times smaller is named in the warning.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from roorient.absolute.similarity import Similarity
from roorient.errors import ModelError

FAR = 3.0  # m0 above FAR times sigma0: look for slips
BETTER = 5.0  # a slip is named when its m0 is at least BETTER times smaller
FOOT = 0.3048  # m

#: (what the message calls it, how the known coordinates change)
SLIPS: tuple[tuple[str, Callable[[np.ndarray], np.ndarray]], ...] = (
    ("X and Y swapped, or one of them mirrored (a left-handed control system such as a "
     "survey system with X north, Y east: --control-axes NEU or a '# axes: NEU' line "
     "reads it)", lambda o: o[:, [1, 0, 2]]),
    ("Z pointing down (heights negated)", lambda o: o * np.array([1.0, 1.0, -1.0])),
    ("heights in feet with X, Y in metres", lambda o: o * np.array([1.0, 1.0, FOOT])),
    ("heights in metres with X, Y in feet", lambda o: o * np.array([1.0, 1.0, 1 / FOOT])),
)


def expected_sigma0(sim: Similarity, has_sigmas: bool) -> float | None:
    """The sigma0 the control's sigmas imply: the a priori one, else 1 with sigmas."""
    if sim.sigma0 is not None:
        return sim.sigma0
    return 1.0 if has_sigmas else None


def check_slips(sim: Similarity, known: np.ndarray, refit: Callable[[np.ndarray], Similarity],
                has_sigmas: bool) -> str | None:
    """A warning when the fit is far worse than the sigmas allow, naming the slip that
    fits far better if one does (see the module docstring); None when the fit is fine
    or nothing can be said."""
    if sim.m0 is None or sim.dof < 1:
        return None
    ref = expected_sigma0(sim, has_sigmas)
    if ref is not None and not sim.m0 > FAR * ref:
        return None
    best: tuple[float, str] | None = None
    for name, change in SLIPS:
        try:
            alt = refit(change(np.asarray(known, float)))
        except ModelError:
            continue
        if not alt.rotation[2, 2] > 0:
            continue  # it needs the model upside down (its Z axis tilted past 90 degrees)
        if alt.m0 is not None and alt.m0 * BETTER <= sim.m0 and (best is None or
                                                                  alt.m0 < best[0]):
            best = (alt.m0, name)
    if best is not None:
        return (f"the control fits far better with {best[1]}: m0 = {best[0]:.4g} instead of "
                f"{sim.m0:.4g}; check the control's axes and units")
    if ref is None:
        return None
    largest = ""
    obs = sim.obs_stats
    if obs.largest >= 0:
        i, k = divmod(int(np.flatnonzero(sim.used.ravel())[obs.largest]), 3)
        largest = (f"; the largest test value is {sim.points[i]!r} {'XYZ'[k]} "
                   f"({obs.test} = {float(obs.w[obs.largest]):.3g}, estimated blunder "
                   f"{float(obs.blunder[obs.largest]):.4g}): a blunder?")
    return (f"m0 = {sim.m0:.4g} is {sim.m0 / ref:.3g} times the sigma0 of {ref:.4g} the "
            "control's sigmas allow, and none of the usual slips (X and Y swapped, a "
            f"left-handed system, Z down, heights in feet) fits far better{largest}")
