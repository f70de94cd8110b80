"""The :func:`scipy.integrate.solve_ivp` methods (RK23, RK45, DOP853, Radau, BDF, LSODA).

SciPy's own driver: every step is taken in Python by one of SciPy's stepper
classes, with dense output to the sample times. Slower than
:mod:`reflexlite.simulation.integrators.odeint` (the step loop costs more than the
right-hand side), kept for comparison and for the tolerance-convergence tests.
"""

from __future__ import annotations

import functools

from scipy.integrate import solve_ivp

#: The methods of :func:`scipy.integrate.solve_ivp` offered here.
METHODS = ("RK23", "RK45", "DOP853", "Radau", "BDF", "LSODA")


def integrate(f, a, b, y, t_eval, rtol, atol, *, method):
    """Integrate ``dy/dt = f(t, y)`` on ``[a, b]`` from ``y`` with :func:`scipy.integrate.solve_ivp`.

    Parameters
    ----------
    f : callable
        ``f(t, y) -> sequence`` of derivatives.
    a, b : float
        The interval.
    y : ndarray, shape (n,)
        State at ``a``.
    t_eval : ndarray
        Output times in ``[a, b]``, increasing.
    rtol, atol : float
        Tolerances.
    method : str
        One of :data:`METHODS`.

    Returns
    -------
    states : ndarray, shape (n, len(t_eval))
    nfev : int
        Right-hand-side evaluations.
    """
    sol = solve_ivp(f, (a, b), y, method=method, rtol=rtol, atol=atol, t_eval=t_eval)
    if not sol.success:
        raise RuntimeError(f"solve_ivp ({method}) failed on [{a}, {b}] s: {sol.message}")
    return sol.y, int(sol.nfev)


def integrator(method):
    """The integrator function of one :func:`scipy.integrate.solve_ivp` method.

    Parameters
    ----------
    method : str
        One of :data:`METHODS`.

    Returns
    -------
    callable
        :func:`integrate` with ``method`` bound: ``(f, a, b, y, t_eval,
        rtol, atol) -> (states, nfev)``.

    Raises
    ------
    ValueError
        If ``method`` is not one of :data:`METHODS`.
    """
    if method not in METHODS:
        raise ValueError(f"method must be one of {', '.join(METHODS)}, got {method!r}")
    return functools.partial(integrate, method=method)
