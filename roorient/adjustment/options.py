"""How to adjust: the settings every path of the pipeline reads."""

from __future__ import annotations

from dataclasses import dataclass

from roorient.solve import COND_LIMIT
from roorient.stats import ALPHA, ALPHA0, BETA, Levels

#: a rotation centre: "diagonal" (eq. 11's diagonalising centre), "base" (b, 0, 0) or
#: explicit (x_d, y_d, z_d) in the model's length unit
CentreSpec = str | tuple[float, float, float]


@dataclass(frozen=True)
class AdjustOptions:
    """How to adjust.  ``base``/``height`` override what a file carries."""

    base: float | None = None
    height: float | None = None
    centre: CentreSpec = "diagonal"
    sigma0: float | None = None
    method: str = "auto"
    cond_limit: float = COND_LIMIT
    alpha: float = ALPHA  # global test
    alpha0: float = ALPHA0  # single-observation tests
    beta: float = BETA  # power of the MDB
    snoop: bool = False  # iterative data snooping (roorient.adjustment.robust)
    robust: str | None = None  # IRLS weight function: huber, danish, igg3
    #: the element set solved for: "dependent" (eq. 1) or "independent" (eq. 1i,
    #: ``roorient.elements``)
    elements: str = "dependent"
    #: lines about the settings themselves (the config file they came from), added to the
    #: ``warnings`` of every record
    notes: tuple[str, ...] = ()

    @property
    def levels(self) -> Levels:
        return Levels(alpha=self.alpha, alpha0=self.alpha0, beta=self.beta)

    @property
    def plain(self) -> AdjustOptions:
        """The same settings without snooping and IRLS (one ordinary adjustment)."""
        from dataclasses import replace

        return replace(self, snoop=False, robust=None)
