"""reflexlite.expected.scores: selectivity (ROC AUC) by hand, sign disagreements, errors."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from reflexlite.expected.scores import opposite_signs, selectivity

EXPECTED = np.array([[1, 0, -1], [0, 1, 0]])  # 3 connections, 3 unconnected pairs


def test_perfect_and_inverted_separation():
    assert selectivity([[0.9, 0.1, -0.8], [0.2, 0.7, 0.0]], EXPECTED) == 1.0
    assert selectivity([[0.1, 0.9, -0.1], [0.8, 0.0, 0.7]], EXPECTED) == 0.0


def test_by_hand_with_ties():
    # connected |s| = 0.5, 0.2, 0.2 ; unconnected = 0.2, 0.1, 0.0
    # pairs won: 0.5 beats 3; each 0.2 beats 2 and ties 1 -> (3 + 2.5 + 2.5) / 9
    strength = [[0.5, 0.2, -0.2], [0.1, 0.2, 0.0]]
    assert selectivity(strength, EXPECTED) == pytest.approx(8 / 9)


def test_signed_penalises_wrong_signs():
    strength = [[0.9, 0.1, 0.8], [0.2, 0.7, 0.0]]  # entry (0, 2) has the wrong sign
    assert selectivity(strength, EXPECTED) == 1.0
    # -0.8 ranks below all three unconnected pairs: (3 + 3 + 0) / 9
    assert selectivity(strength, EXPECTED, signed=True) == pytest.approx(6 / 9)


@settings(max_examples=50, deadline=None)
@given(st.integers(0, 2**32 - 1))
def test_matches_the_pairwise_definition(seed):
    rng = np.random.default_rng(seed)
    expected = rng.integers(-1, 2, size=(3, 5))
    expected[0, 0], expected[0, 1] = 1, 0  # both kinds present
    strength = np.round(rng.standard_normal((3, 5)), 1)  # rounding makes ties
    pos = np.abs(strength[expected != 0])
    neg = np.abs(strength[expected == 0])
    want = np.mean([(p > n) + 0.5 * (p == n) for p in pos for n in neg])
    assert selectivity(strength, expected) == pytest.approx(want)


def test_errors():
    with pytest.raises(ValueError, match="expected has shape"):
        selectivity(np.zeros((2, 3)), np.ones((3, 2)))
    with pytest.raises(ValueError, match="both connected"):
        selectivity(np.zeros((2, 2)), np.ones((2, 2)))
    with pytest.raises(ValueError, match="both connected"):
        selectivity(np.zeros((2, 2)), np.zeros((2, 2)))
    with pytest.raises(ValueError, match="strength contains a non-finite"):
        selectivity([[np.nan, 0.0]], [[1, 0]])


def test_opposite_signs():
    a = [[0.5, -0.1, 0.0], [0.2, 0.0, -0.3]]
    b = [[-0.4, -0.2, 0.7], [-0.1, 0.3, 0.0]]
    got = opposite_signs(a, b, ["M_a", "M_b"], ["s1", "s2", "s3"])
    assert got == [("M_a", "s1", 0.5, -0.4), ("M_b", "s1", 0.2, -0.1)]
    assert opposite_signs(a, a, ["M_a", "M_b"], ["s1", "s2", "s3"]) == []
    with pytest.raises(ValueError, match="must both be"):
        opposite_signs(a, b, ["M_a"], ["s1", "s2", "s3"])
