"""The adjust record's numbers read back bit for bit to the floats they were written
from, whether a column is formatted float by float (``float.__repr__``, what
``json.dumps`` writes) or in bulk by orjson (``roorient.template.spell``).  The two
spell the same digits except for 1e-11 <= |x| < 1e-4 (repr 2.5e-05, orjson 0.000025):
both texts are parsed and compared as values (docs/records.md, "Numbers")."""

from __future__ import annotations

import json
import math

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from roorient.template import BULK, negated, spell


def _same_bits(texts, values):
    """Every text reads back (json.loads, and float) to exactly the bits of its value;
    non-finite values are null."""
    v = np.asarray(list(values), dtype=float)
    assert len(texts) == len(v)
    finite = np.isfinite(v)
    assert all(t == "null" for t, f in zip(texts, finite.tolist()) if not f)
    kept = [t for t, f in zip(texts, finite.tolist()) if f]
    by_json = json.loads("[" + ",".join(kept) + "]")
    assert all(isinstance(x, float) for x in by_json)
    for back in (np.array(by_json, dtype=float), np.array([float(t) for t in kept])):
        assert np.array_equal(back.view(np.uint64), v[finite].view(np.uint64))


def _same_digits(texts, values):
    """Outside 1e-11 <= |x| < 1e-4 the text is repr's, character for character."""
    odd = [(t, v) for t, v in zip(texts, values)
           if math.isfinite(v) and not (1e-11 <= abs(v) < 1e-4) and t != repr(v)]
    assert not odd, odd[:5]


def test_bulk_spelling_reads_back_bit_for_bit_on_random_bit_patterns():
    rng = np.random.default_rng(20261215)
    values = rng.integers(0, 2**64, 200_000, dtype=np.uint64).view(np.float64)
    texts = spell(values)
    _same_bits(texts, values.tolist())
    _same_digits(texts, values.tolist())


def test_bulk_spelling_reads_back_at_every_decade_and_boundary():
    rng = np.random.default_rng(7)
    decades = np.concatenate([rng.uniform(1, 10, 2000) * 10.0 ** e for e in range(-30, 31)])
    edges = []
    for e in range(-30, 31):
        x = 10.0 ** e
        edges += [x, np.nextafter(x, 0), np.nextafter(x, np.inf), -x]
    values = np.concatenate([decades, edges, [0.0, -0.0, 5e-324, 2.2250738585072014e-308,
                                              1.7976931348623157e308, np.nan, np.inf,
                                              -np.inf, 1e-11, 1e-4, 2.5e-05, -3e-07]])
    assert len(values) >= BULK
    texts = spell(values)
    _same_bits(texts, values.tolist())
    _same_digits(texts, values.tolist())


@settings(max_examples=200, deadline=None)
@given(st.lists(st.floats(allow_nan=True, allow_infinity=True), min_size=BULK,
                max_size=3 * BULK))
def test_bulk_spelling_reads_back_on_any_column(values):
    texts = spell(np.array(values, dtype=float))
    _same_bits(texts, values)
    _same_digits(texts, values)


def test_short_and_long_columns_read_back_alike():
    """Short columns are repr's text, long ones orjson's: the small magnitudes are
    spelled otherwise (2.5e-05 and 0.000025), every value is the same."""
    values = np.array([2.5e-05, 1e16, 1e-07, 0.1, 123456789.0, -0.0] * BULK)
    short, long = spell(values[:6]), spell(values)[:6]
    assert short == [repr(v) for v in values[:6].tolist()]
    assert short[0] == "2.5e-05" and long[0] == "0.000025"  # orjson's own spelling
    assert [json.loads(t) for t in short] == [json.loads(t) for t in long]
    _same_bits(long, values[:6].tolist())


def test_negated_text_is_the_text_of_the_negated_value():
    """corrections = -base_elements are written from the elements' own strings: the text of
    minus each value, for random bit patterns, zeros of both signs and non-finite values."""
    rng = np.random.default_rng(7)
    bits = rng.integers(0, 2**64, size=50_000, dtype=np.uint64).view(np.float64)
    values = np.concatenate([bits, [0.0, -0.0, math.inf, -math.inf, math.nan, 1e-5, -2.5e-7]])
    want = [(-v + 0.0) if math.isfinite(v) else None for v in values.tolist()]
    texts = negated(spell(values))
    _same_bits([t for t, w in zip(texts, want) if w is not None],
               [w for w in want if w is not None])
    assert all(t == "null" for t, w in zip(texts, want) if w is None)
    assert "-0.0" not in texts
