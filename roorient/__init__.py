"""roorient: relative orientation of stereo models from measured y-parallaxes.

The library depends on numpy only.  The usual entry points are::

    from roorient import adjust, read_models   # also weight_numbers, sweep (planning)
    from roorient.relative.iterate import orient         # from image coordinates
    from roorient.design.simulate import simulate     # synthetic parallaxes
    result = adjust(x, y, z, py, base=90.0)          # arrays in, frozen result out
    for model in read_models("samples/gruber6.csv"):  # or a parsed CSV
        print(adjust(model).to_dict())

Conventions (axes, signs, units) are documented in ``roorient.model`` and
in the README.
"""

__version__ = "0.1.0"

from typing import TYPE_CHECKING

from roorient.errors import (  # noqa: E402
    GeometryError,
    InputError,
    ModelError,
    RoorientError,
)

if TYPE_CHECKING:
    from roorient.adjustment.stream import adjust, adjust_many
    from roorient.design.weights import sweep, weight_numbers
    from roorient.io.parallax import ParsedModel, read_models
    from roorient.result import AdjustmentResult, Element, FailedModel

__all__ = [
    "__version__",
    "adjust",
    "adjust_many",
    "read_models",
    "ParsedModel",
    "AdjustmentResult",
    "FailedModel",
    "Element",
    "RoorientError",
    "InputError",
    "ModelError",
    "GeometryError",
    "weight_numbers",
    "sweep",
]

#: exported lazily (PEP 562), so that importing roorient (every command, ``--help``)
#: does not pay for the adjust pipeline, and ``roorient adjust`` not for planning
_LAZY = {
    "adjust": "roorient.adjustment.stream",
    "adjust_many": "roorient.adjustment.stream",
    "read_models": "roorient.io.parallax",
    "ParsedModel": "roorient.io.parallax",
    "AdjustmentResult": "roorient.result",
    "Element": "roorient.result",
    "FailedModel": "roorient.result",
    "weight_numbers": "roorient.design.weights",
    "sweep": "roorient.design.weights",
}


def __getattr__(name: str) -> object:
    if name in _LAZY:
        import importlib

        value = getattr(importlib.import_module(_LAZY[name]), name)
        globals()[name] = value  # once
        return value
    raise AttributeError(f"module 'roorient' has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(__all__))
