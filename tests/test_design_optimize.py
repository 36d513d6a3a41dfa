"""The layout optimizer: known optima, local optimality, comparison with the paper."""

from __future__ import annotations

import itertools

import numpy as np
import pytest

from roorient.design.layouts import grid_layout, paper_layout, subset
from roorient.design.optimize import objective_of, optimize
from roorient.design.weights import weight_numbers


@pytest.mark.parametrize("objective", ["det", "trace"])
def test_six_points_are_von_gruber(objective):
    """From a grid, six points for det/trace land on the von Gruber positions."""
    g = grid_layout(90.0, 80.0, 7, 5, 152.0)
    res = optimize(g, 6, objective)
    got = sorted(zip(res.design.layout.x.tolist(), res.design.layout.y.tolist()))
    assert got == sorted([(0.0, 0.0), (90.0, 0.0), (0.0, 80.0), (90.0, 80.0),
                          (0.0, -80.0), (90.0, -80.0)])


@pytest.mark.parametrize("objective", ["dphi", "domega", "trace", "det"])
def test_no_single_swap_improves(objective):
    """The result is a local optimum: checked here by brute force over all swaps."""
    g = grid_layout(90.0, 80.0, 5, 5, 152.0)
    res = optimize(g, 8, objective)
    chosen = list(res.chosen)
    best = res.value
    for pos, j in itertools.product(range(len(chosen)), range(g.n)):
        if j in chosen:
            continue
        trial = chosen.copy()
        trial[pos] = j
        r = weight_numbers(subset(g, trial), reference=res.design.reference)
        if r.singular:
            continue
        assert objective_of(r, objective) >= best - 1e-9 * abs(best)


def test_not_worse_than_paper_layout_on_the_same_candidates():
    """The 13 x 13 grid contains the 20-point case M layout; the optimum is at least as good."""
    g = grid_layout(90.0, 80.0, 13, 13, 152.0)
    m = paper_layout(20, "M")
    cand = set(zip(g.x.round(9).tolist(), g.y.round(9).tolist()))
    assert set(zip(m.x.round(9).tolist(), m.y.round(9).tolist())) <= cand
    res = optimize(g, 20, "dphi")
    paper = weight_numbers(m, reference=res.design.reference)
    assert res.value <= objective_of(paper, "dphi")
    assert res.comparisons[1]["objective"] == pytest.approx(objective_of(paper, "dphi"))


def test_bad_requests():
    g = grid_layout(90.0, 80.0, 3, 3, 152.0)
    with pytest.raises(ValueError):
        optimize(g, 10)
    with pytest.raises(ValueError):
        optimize(g, 6, "nonsense")
    assert np.isfinite(optimize(g, 9).value)
