"""A chain linearised about a posture: its stiffness by central differences, its exact pulse response.

About a posture ``q*``, small motions ``dq`` of a chain obey

    M dq'' + D dq' + K dq = tau(t),

with ``M`` the mass matrix, ``D`` the damping and ``K = -d tau_static/dq``
the stiffness (:func:`jacobian` of the static torques, by central
differences). For a constant generalised force ``f`` on ``[0, T]`` from rest
the state ``x = (dq, dq')`` follows ``x' = A x + b`` with ``A = [[0, I],
[-M^-1 K, -M^-1 D]]`` and ``b = (0, M^-1 f)``: ``x(t)`` is the last column
of the exponential of the augmented matrix ``[[A, b], [0, 0]] t``
(:func:`pulse_response`), and after ``T`` the free response ``e^{A (t -
T)} x(T)``. The reflex test's choice of stretcher
(:meth:`reflexlite.bodies.planar.PlanarBody.channels`) and the body's
predicted connectivity (:mod:`reflexlite.expected.linear`) both use it.
"""

from __future__ import annotations

import numpy as np
from scipy.linalg import expm

#: Central-difference step (rad) of :func:`jacobian`.
FD_STEP = 1e-6


def jacobian(f, q, h=FD_STEP):
    """Central-difference Jacobian of ``f(q)``, with an absolute step (a relative one vanishes at 0).

    Parameters
    ----------
    f : callable
        ``f(q) -> ndarray, shape (m,)``.
    q : ndarray, shape (n,)
        The point.
    h : float
        The step.

    Returns
    -------
    ndarray, shape (m, n)
        ``df/dq`` at ``q``.
    """
    return np.column_stack([(f(q + h * e) - f(q - h * e)) / (2 * h) for e in np.eye(len(q))])


def pulse_response(M, K, D, force, duration, times):
    """Response ``(dq, dq')`` of ``M dq'' + D dq' + K dq = f`` from rest to ``f`` held on ``[0, duration]``.

    Parameters
    ----------
    M, K, D : ndarray, shape (n, n)
        Mass, stiffness and damping matrices.
    force : ndarray, shape (n,)
        The generalised force while the pulse lasts.
    duration : float
        Pulse length in s.
    times : sequence of float
        Times (s, ``>= 0``) at which to return the response; not checked.

    Returns
    -------
    dq, ddq : ndarray, shape (len(times), n)
        Displacement and velocity at each time.
    """
    n = M.shape[0]
    Minv = np.linalg.inv(M)
    A = np.block([[np.zeros((n, n)), np.eye(n)], [-Minv @ K, -Minv @ D]])
    aug = np.zeros((2 * n + 1, 2 * n + 1))
    aug[: 2 * n, : 2 * n] = A
    aug[n : 2 * n, -1] = Minv @ force

    def during(t):  # state at t <= duration: the integral of e^{A s} b over [0, t]
        return expm(aug * t)[: 2 * n, -1]

    end = during(duration)
    out = np.array([during(t) if t <= duration else expm(A * (t - duration)) @ end for t in times])
    return out[:, :n], out[:, n:]
