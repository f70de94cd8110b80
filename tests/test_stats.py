"""Interval estimates: the Wilson interval against known values and the old closed form, and bad input."""

import math

import numpy as np
import pytest

from reflexlite.stats import mean_interval, wilson_interval


def closed_form(k, n, z=1.959963984540054):
    """The Wilson interval written out (the formula the package used before it called SciPy)."""
    phat = k / n
    denom = 1 + z * z / n
    centre = (phat + z * z / (2 * n)) / denom
    half = z * math.sqrt(phat * (1 - phat) / n + z * z / (4 * n * n)) / denom
    return (0.0 if k == 0 else max(0.0, centre - half)), (1.0 if k == n else min(1.0, centre + half))


def test_wilson_interval():
    assert wilson_interval(0, 20) == (0.0, pytest.approx(0.1611, abs=1e-4))
    low, high = wilson_interval(5, 10)
    assert low == pytest.approx(0.2366, abs=1e-4) and high == pytest.approx(0.7634, abs=1e-4)
    assert wilson_interval(20, 20)[1] == 1.0


@pytest.mark.slow
def test_wilson_interval_equals_the_closed_form():
    for n in range(1, 41):
        for k in range(n + 1):
            np.testing.assert_allclose(wilson_interval(k, n), closed_form(k, n), rtol=0, atol=1e-15)


def test_wilson_interval_of_no_trials_is_nan():
    assert all(math.isnan(x) for x in wilson_interval(0, 0))


@pytest.mark.parametrize("k, n, message", [
    (3, -1, "n must be a non-negative integer, got -1"),
    (5, 3, "k must not exceed n = 3, got 5"),
    (-1, 10, "k must be a non-negative integer, got -1"),
    (1.5, 3, "k must be a non-negative integer, got 1.5"),
    (1, 2.0, "n must be a non-negative integer, got 2.0"),
    (True, 3, "k must be a non-negative integer, got True"),
    (1, 0, "k must not exceed n = 0, got 1"),
])
def test_wilson_interval_rejects_bad_counts(k, n, message):
    with pytest.raises(ValueError, match=message.replace("(", r"\(").replace(")", r"\)")):
        wilson_interval(k, n)


def test_wilson_interval_takes_numpy_counts_and_a_level():
    assert wilson_interval(np.int64(5), np.int64(10)) == wilson_interval(5, 10)
    narrow, wide = wilson_interval(5, 10, level=0.5), wilson_interval(5, 10, level=0.99)
    assert wide[0] < narrow[0] < 0.5 < narrow[1] < wide[1]
    with pytest.raises(ValueError, match="level must lie in"):
        wilson_interval(5, 10, level=1.0)


def test_mean_interval():
    mean, low, high = mean_interval([0.5, 0.7, 0.9])
    assert mean == pytest.approx(0.7) and 0.0 <= low < mean < high <= 1.0
    assert math.isnan(mean_interval([])[0]) and math.isnan(mean_interval([0.4])[1])
    assert mean_interval([1.0, 1.0]) == (1.0, 1.0, 1.0)
    with pytest.raises(ValueError, match="values contains a non-finite value"):
        mean_interval([0.5, float("nan")])
