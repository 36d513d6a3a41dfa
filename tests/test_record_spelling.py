"""The adjust record's numbers are spelled as ``json.dumps`` (``float.__repr__``) spells
them, whether a column is formatted float by float or in bulk (``roorient.template.spell``:
orjson with repr's spelling restored where the two differ)."""

from __future__ import annotations

import math

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from roorient.template import BULK, negated, spell


def _reference(values):
    return [repr(v) if math.isfinite(v) else "null" for v in values]


def test_bulk_spelling_is_repr_on_random_bit_patterns():
    rng = np.random.default_rng(20261215)
    values = rng.integers(0, 2**64, 200_000, dtype=np.uint64).view(np.float64)
    assert spell(values) == _reference(values.tolist())


def test_bulk_spelling_is_repr_at_every_decade_and_boundary():
    rng = np.random.default_rng(7)
    decades = np.concatenate([rng.uniform(1, 10, 2000) * 10.0 ** e for e in range(-30, 31)])
    edges = []
    for e in range(-30, 31):
        x = 10.0 ** e
        edges += [x, np.nextafter(x, 0), np.nextafter(x, np.inf), -x]
    values = np.concatenate([decades, edges, [0.0, -0.0, 5e-324, 2.2250738585072014e-308,
                                              1.7976931348623157e308, np.nan, np.inf,
                                              -np.inf]])
    assert len(values) >= BULK
    assert spell(values) == _reference(values.tolist())


@settings(max_examples=200, deadline=None)
@given(st.lists(st.floats(allow_nan=True, allow_infinity=True), min_size=BULK,
                max_size=3 * BULK))
def test_bulk_spelling_is_repr_on_any_column(values):
    assert spell(np.array(values, dtype=float)) == _reference(values)


def test_short_columns_and_long_columns_spell_alike():
    values = np.array([2.5e-05, 1e16, 1e-07, 0.1, 123456789.0, -0.0] * BULK)
    assert spell(values[:6]) == spell(values)[:6] == _reference(values[:6].tolist())


def test_negated_text_is_the_text_of_the_negated_value():
    """corrections = -base_elements are written from the elements' own strings: the text of
    minus each value, for random bit patterns, zeros of both signs and non-finite values."""
    rng = np.random.default_rng(7)
    bits = rng.integers(0, 2**64, size=50_000, dtype=np.uint64).view(np.float64)
    values = np.concatenate([bits, [0.0, -0.0, math.inf, -math.inf, math.nan, 1e-5, -2.5e-7]])
    want = [repr(-v + 0.0) if math.isfinite(v) else "null" for v in values.tolist()]
    assert negated(spell(values)) == want
