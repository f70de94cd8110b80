"""A limb linearised at rest, and its exact response to a tension pulse.

Linearised at its rest posture ``q*`` (all muscles relaxed:
:meth:`~reflexlite.model.body_model.BodyModel.rest_state`), a limb obeys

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
force on ``[0, T]`` (:func:`reflexlite.bodies.linear.pulse_response`: the
matrix exponential of the state matrix augmented by the input). For a short
pulse, ``dq(T) = M^-1 r_i T^2 / 2 + O(T^3)``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.linalg import eigh

from .. import _validate as check
from ..bodies.kinematics import frames
from ..bodies.linear import pulse_response as chain_pulse_response
from ..bodies.paths import path_law
from ..model import BodyModel

_FD_STEP = 1e-6  # central-difference step (m, m/s) of the muscles' stiffness and damping

# Every bad input raises ValueError, even a wrong type (the package's convention).
# ruff: noqa: TRY004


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
        return np.sqrt(eigh(0.5 * (self.K + self.K.T), self.M, eigvals_only=True)) / (2 * np.pi)


def linearize(model, side):
    """:class:`Linearization` of one limb of a model at its rest posture, all muscles relaxed.

    Parameters
    ----------
    model : BodyModel
        The body and its muscle models (whose relaxed forces are the limb's
        passive stiffness and damping, :meth:`~reflexlite.model.body_model.BodyModel.relaxed_forces`).
    side : str
        The limb (``"R"``).

    Returns
    -------
    Linearization
        ``M``, ``K``, ``D`` and the moment arms at the rest posture.

    Raises
    ------
    ValueError
        If ``model`` is not a BodyModel, ``side`` no limb of it, no rest
        posture is found, or the rest posture is not stable (``K`` not
        positive definite).
    """
    if not isinstance(model, BodyModel):
        raise ValueError(f"model must be a BodyModel, got {type(model).__name__}")
    forces = model.relaxed_forces(side)  # checks the side
    limb = model.body.limb(side)
    chain = limb.chain
    k = model.body.sides.index(side)
    q = model.rest_state()[model.limb_states[k][: chain.n_joints]]
    K = model.static_stiffness(side, q)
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
    duration = check.positive("duration", duration)
    times = check.finite_array("times", times, ndim=1)
    if np.any(times < 0):
        raise ValueError("times must be non-negative")
    return chain_pulse_response(lin.M, lin.K, lin.D, np.asarray(force, dtype=float), duration, times)
