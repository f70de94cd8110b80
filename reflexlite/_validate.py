"""Input checks shared by the parameter records, the simulator and the recordings.

Every check raises :class:`ValueError` whose message starts with the name of
the offending field, so that a user can find the bad value without a traceback.
"""

from __future__ import annotations

import math
import numbers

import numpy as np


def finite(name, value):
    """Return ``value`` as a float, raising if it is not a finite real number."""
    # numbers only: float() would also take the string "1.2" or True
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise ValueError(f"{name} must be a real number, got {value!r}")
    x = float(value)
    if not math.isfinite(x):
        raise ValueError(f"{name} must be finite, got {value!r}")
    return x


def positive(name, value):
    """Return ``value`` as a float, raising unless it is finite and > 0."""
    x = finite(name, value)
    if x <= 0.0:
        raise ValueError(f"{name} must be positive, got {value!r}")
    return x


def non_negative(name, value):
    """Return ``value`` as a float, raising unless it is finite and >= 0."""
    x = finite(name, value)
    if x < 0.0:
        raise ValueError(f"{name} must be non-negative, got {value!r}")
    return x


def in_range(name, value, low, high, *, low_open=False, high_open=False):
    """Return ``value`` as a float, raising unless it lies in the given interval."""
    x = finite(name, value)
    bad_low = x <= low if low_open else x < low
    bad_high = x >= high if high_open else x > high
    if bad_low or bad_high:
        lb = "(" if low_open else "["
        hb = ")" if high_open else "]"
        raise ValueError(f"{name} must lie in {lb}{low}, {high}{hb}, got {value!r}")
    return x


def integer(name, value, minimum=0):
    """Return ``value`` as an int, raising unless it is an integer >= ``minimum`` (bools excluded)."""
    if isinstance(value, bool) or not isinstance(value, numbers.Integral) or value < minimum:
        what = "a positive" if minimum == 1 else ("a non-negative" if minimum == 0 else f"an >= {minimum}")
        raise ValueError(f"{name} must be {what} integer, got {value!r}")
    return int(value)


def point(name, value):
    """Return ``value`` as a tuple of two finite floats (a planar point)."""
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be a pair of numbers, got {value!r}") from None
    if arr.shape != (2,):
        raise ValueError(f"{name} must be a pair (x, y), got shape {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{name} must be finite, got {value!r}")
    return (float(arr[0]), float(arr[1]))


def finite_array(name, value, *, ndim=None, dtype=float):
    """Return ``value`` as a float array, raising on NaN/inf or a wrong ``ndim``."""
    try:
        arr = np.asarray(value, dtype=dtype)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be numeric") from None
    if ndim is not None and arr.ndim != ndim:
        raise ValueError(f"{name} must be {ndim}-dimensional, got shape {arr.shape}")
    bad = ~np.isfinite(arr)
    if bad.any():
        idx = tuple(int(i) for i in np.argwhere(bad)[0])
        raise ValueError(f"{name} contains a non-finite value ({arr[idx]}) at index {idx}")
    return arr


def choice(name, value, options):
    """Return ``value`` if it is one of ``options``, else raise naming them."""
    try:
        known = value in options
    except TypeError:  # unhashable, e.g. a list
        known = False
    if not known:
        raise ValueError(f"{name} must be one of {sorted(options)}, got {value!r}")
    return value
