"""A limb linearised at rest, and its exact response to a tension pulse.

Linearised at its rest posture ``q*`` (all muscles relaxed; :func:`rest_posture`),
a limb obeys

    M dq'' + D dq' + K dq = tau(t),

with ``M`` the mass matrix (:meth:`~reflexlite.bodies.chain.Chain.mass_matrix`),
``K = -d tau_static/dq`` the stiffness of gravity, the joint springs and
limits and the muscles' passive forces (``sum_m k_m g_m g_m^T + F_m
d^2 l_m/dq^2``, ``g_m = dl_m/dq``; central differences of the analytic static
torques), ``D`` the joint damping plus the muscles' ``d_m g_m g_m^T``
(``k_m = dF_m/dl``, ``d_m = dF_m/dv``). A muscle's own states (an ECCEROBOT
spool) are held at rest: right for a gearbox that is not back-drivable. A
tension ``u`` in muscle ``i`` does the generalised work ``-u dl_i = u r_i .
dq``: its generalised force is ``u r_i`` with ``r_i = -g_i`` its moment arms.

:func:`pulse_response` integrates the linear system exactly for a constant
force on ``[0, T]`` (the matrix exponential of the state matrix augmented by
the input). For a short pulse, ``dq(T) = M^-1 r_i T^2 / 2 + O(T^3)``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.linalg import expm
from scipy.optimize import root

from .. import _validate as check
from ..bodies.kinematics import frames
from ..bodies.limb import Limb
from ..bodies.paths import path_law
from ..muscles import HillParams, muscle_params

_FD_STEP = 1e-6  # central-difference step (rad, m, m/s) for the stiffness and damping

# Every bad input raises ValueError, even a wrong type (the package's convention).
# ruff: noqa: TRY004


def muscle_record(muscle):
    """A muscle model's parameter record from a name (``"hill"``, ...) or the record itself.

    Parameters
    ----------
    muscle : str or muscle parameter record
        A key of :data:`reflexlite.muscles.MUSCLE_MODELS`, or a record with a
        ``bind`` method (returned as it is).

    Returns
    -------
    HillParams or EccerobotParams or PhysiologicalParams
        The parameter record.

    Raises
    ------
    ValueError
        If ``muscle`` is an unknown name or not a parameter record.
    """
    if isinstance(muscle, str):
        return muscle_params(muscle)
    if not hasattr(muscle, "bind"):
        raise ValueError(f"muscle must be a muscle-model name or parameter record, got {muscle!r}")
    return muscle


def bound_laws(limb, gravity, muscle="hill", external=None):
    """The law of every muscle of a limb (muscles, then externals), bound to its path.

    Each law is ``params.bind(hanging_length)`` with the lengths of
    :meth:`~reflexlite.bodies.limb.Limb.hanging_lengths`, as
    :class:`reflexlite.model.body_model.HipModel` binds its muscles. External muscles
    default to ``HillParams()``.

    Parameters
    ----------
    limb : Limb
        The limb whose muscles and externals are bound.
    gravity : float
        Gravitational acceleration in m/s^2 (sets the hanging posture).
    muscle : str or muscle parameter record, default "hill"
        The model of the limb's own muscles (:func:`muscle_record`).
    external : str or muscle parameter record, optional
        The model of the external muscles; default ``HillParams()``.

    Returns
    -------
    list
        One bound muscle law per name of
        :attr:`~reflexlite.bodies.limb.Limb.all_names`, in that order.
    """
    muscle = muscle_record(muscle)
    external = HillParams() if external is None else muscle_record(external)
    hanging = limb.hanging_lengths(gravity)
    return [(muscle if name in limb.muscle_names else external).bind(hanging[name])
            for name in limb.all_names]


def relaxed_forces(laws):
    """``F(length, speed)`` (N) of each law at activation 0 with its own states at rest.

    Parameters
    ----------
    laws : sequence
        Bound muscle laws (:func:`bound_laws`).

    Returns
    -------
    list of callable
        ``force(length, speed)`` in N (length in m, speed in m/s), one per law.
    """
    out = []
    for law in laws:
        y0 = np.asarray(law.initial_state(), dtype=float)
        out.append(lambda length, speed, law=law, y0=y0: law.force(0.0, length, speed, y0, 0))
    return out


def bind_laws(limb, gravity, muscle="hill", external=None):
    """:func:`relaxed_forces` of :func:`bound_laws`: what :func:`linearize` takes.

    Parameters
    ----------
    limb : Limb
        The limb whose muscles and externals are bound.
    gravity : float
        Gravitational acceleration in m/s^2 (sets the hanging posture).
    muscle : str or muscle parameter record, default "hill"
        The model of the limb's own muscles (:func:`muscle_record`).
    external : str or muscle parameter record, optional
        The model of the external muscles; default ``HillParams()``.

    Returns
    -------
    list of callable
        The relaxed ``force(length, speed)`` of every muscle then external.
    """
    return relaxed_forces(bound_laws(limb, gravity, muscle, external))


def _static_torque(limb, gravity, forces):
    chain = limb.chain
    paths = [path_law(p, chain) for _, p in limb.muscles + limb.externals]

    def torque(q):
        tau = chain.static_torques(q, gravity)
        F = frames(list(q), chain.lengths)
        for path, force in zip(paths, forces):
            length, grad = path(F)
            tau = tau - float(force(length, 0.0)) * np.array(grad)
        return tau

    return torque


def _jacobian(torque, q, h=_FD_STEP):
    # central differences with an absolute step (hybr's own relative step vanishes at q = 0)
    return np.column_stack([(torque(q + h * e) - torque(q - h * e)) / (2 * h) for e in np.eye(len(q))])


def rest_posture(limb, gravity, forces):
    """Joint angles at which the relaxed limb rests.

    The root of the static torques, found from the limb's hanging posture.

    Parameters
    ----------
    limb : Limb
        The limb.
    gravity : float
        Gravitational acceleration in m/s^2.
    forces : list of callable
        :func:`bind_laws`.

    Returns
    -------
    ndarray, shape (n,)
        The rest posture's joint angles (rad).

    Raises
    ------
    ValueError
        If no equilibrium is found near the hanging posture.
    """
    torque = _static_torque(limb, gravity, forces)
    # Newton's method from the hanging posture, which is close; MINPACK's hybr scales its
    # first step by |q0| and stalls where q0 is ~1e-300 (a numerically straight leg)
    q = limb.chain.hanging_posture(gravity)
    for _ in range(50):
        residual = torque(q)
        if np.max(np.abs(residual)) < 1e-12:
            return q
        step = np.linalg.solve(_jacobian(torque, q), residual)
        scale = 1.0
        while scale > 1e-4 and np.max(np.abs(torque(q - scale * step))) >= np.max(np.abs(residual)):
            scale *= 0.5  # backtrack until the residual falls
        q = q - scale * step
    sol = root(torque, q, jac=lambda x: _jacobian(torque, x), method="hybr", tol=1e-12)
    if np.max(np.abs(torque(sol.x))) > 1e-9:  # judged by the residual (see Chain.hanging_posture)
        raise ValueError(f"no rest posture found near the hanging posture: {sol.message}")
    return sol.x


@dataclass(frozen=True)
class Linearization:
    """A limb linearised at its rest posture: ``M dq'' + D dq' + K dq = tau``.

    Attributes
    ----------
    q : ndarray, shape (n,)
        Rest posture (rad).
    M, K, D : ndarray, shape (n, n)
        Mass (kg m^2), stiffness (N m/rad) and damping (N m s/rad) matrices.
    grad : ndarray, shape (m, n)
        ``dl/dq`` of every muscle then external (m/rad); moment arms are ``-grad``.
    stiffness, damping : ndarray, shape (m,)
        ``dF/dl`` (N/m) and ``dF/dv`` (N s/m) of each relaxed muscle.
    names : tuple of str
        Muscles then externals.
    """

    q: np.ndarray
    M: np.ndarray
    K: np.ndarray
    D: np.ndarray
    grad: np.ndarray
    stiffness: np.ndarray
    damping: np.ndarray
    names: tuple

    def moment_arm(self, name):
        """Moment-arm vector ``r = -dl/dq`` of one muscle at rest.

        Parameters
        ----------
        name : str
            One of ``names``.

        Returns
        -------
        ndarray, shape (n,)
            One moment arm in m per joint.
        """
        return -self.grad[self.names.index(name)]

    def frequencies(self):
        """Undamped normal-mode frequencies (generalised eigenproblem ``K v = w^2 M v``).

        Returns
        -------
        ndarray, shape (n,)
            The frequencies in Hz, ascending.
        """
        from scipy.linalg import eigh

        return np.sqrt(eigh(0.5 * (self.K + self.K.T), self.M, eigvals_only=True)) / (2 * np.pi)


def linearize(limb, gravity, forces):
    """:class:`Linearization` of a limb at its rest posture, for given relaxed forces.

    Parameters
    ----------
    limb : Limb
        The limb.
    gravity : float
        Gravitational acceleration in m/s^2.
    forces : list of callable
        The relaxed forces of its muscles then externals (:func:`bind_laws`).

    Returns
    -------
    Linearization
        ``M``, ``K``, ``D`` and the moment arms at the rest posture.

    Raises
    ------
    ValueError
        If ``limb`` is not a Limb, no rest posture is found, or the rest
        posture is not stable (``K`` not positive definite).
    """
    if not isinstance(limb, Limb):
        raise ValueError(f"limb must be a Limb, got {type(limb).__name__}")
    chain = limb.chain
    q = rest_posture(limb, gravity, forces)
    torque = _static_torque(limb, gravity, forces)
    K = -_jacobian(torque, q)
    h = _FD_STEP
    F = frames(list(q), chain.lengths)
    grad, stiff, damp = [], [], []
    for (_, p), force in zip(limb.muscles + limb.externals, forces):
        length, g = path_law(p, chain)(F)
        grad.append(g)
        stiff.append((force(length + h, 0.0) - force(length - h, 0.0)) / (2 * h))
        damp.append((force(length, h) - force(length, -h)) / (2 * h))
    grad, stiff, damp = np.array(grad), np.array(stiff, dtype=float), np.array(damp, dtype=float)
    D = np.diag([j.damping for j in chain.joints]) + (grad.T * damp) @ grad
    if np.min(np.linalg.eigvalsh(0.5 * (K + K.T))) <= 0:
        raise ValueError("the rest posture is not stable (the stiffness matrix is not positive definite)")
    return Linearization(q, chain.mass_matrix(q), K, D, grad, stiff, damp, limb.all_names)


def pulse_response(lin, force, duration, times):
    """Joint response ``(dq, dq')`` of a linearised limb to a constant generalised force on ``[0, duration]``.

    Parameters
    ----------
    lin : Linearization
    force : array_like, shape (n,)
        Generalised force during the pulse (N m), e.g. ``r_i`` for 1 N on muscle ``i``.
    duration : float
        Pulse length in s.
    times : array_like
        Times (s, ``>= 0``) at which to return the response.

    Returns
    -------
    dq, ddq : ndarray, shape (len(times), n)
    """
    n = lin.M.shape[0]
    duration = check.positive("duration", duration)
    times = check.finite_array("times", times, ndim=1)
    if np.any(times < 0):
        raise ValueError("times must be non-negative")
    Minv = np.linalg.inv(lin.M)
    A = np.block([[np.zeros((n, n)), np.eye(n)], [-Minv @ lin.K, -Minv @ lin.D]])
    aug = np.zeros((2 * n + 1, 2 * n + 1))
    aug[: 2 * n, : 2 * n] = A
    aug[n : 2 * n, -1] = Minv @ np.asarray(force, dtype=float)

    def during(t):  # state at t <= duration: the integral of e^{A s} B over [0, t]
        return expm(aug * t)[: 2 * n, -1]

    end = during(duration)
    out = np.array([during(t) if t <= duration else expm(A * (t - duration)) @ end for t in times])
    return out[:, :n], out[:, n:]
