"""Opt-in fast integrators for :func:`reflexlite.simulate` (``method="odeint"``).

The reference path is :func:`scipy.integrate.solve_ivp` (the default of
:func:`reflexlite.simulate`). The methods here give the same recording to
within the tolerances stated in :mod:`reflexlite.integrators.odeint` and
checked in ``tests/test_fast_paths.py``; they are never chosen silently.
"""

from .odeint import FAST_METHODS, integrate_segment

__all__ = ["FAST_METHODS", "integrate_segment"]
