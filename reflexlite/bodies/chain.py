"""One limb's mechanics: a planar serial chain of rigid segments on hinges.

Coordinates (joint angles ``q``, absolute angles ``theta``, the axes ``d`` and
``f`` of a segment, segment points ``(u, v)``) are those of
:mod:`reflexlite.bodies.kinematics`. The energies derived below, the static
torques and the hanging posture are methods :class:`Chain` inherits from
:mod:`reflexlite.bodies.energy`.

Equations of motion (Lagrange)
------------------------------
Segment ``k`` has mass ``m_k``, its centre of mass on the long axis at
``c_k`` from joint ``k``, and moment of inertia ``J_k`` about that centre.
With ``mu_k = m_{k+1} + ... + m_n`` the mass beyond segment ``k``, the chain
has per segment a *first moment* and a *diagonal inertia* about its joint,

    s_k = m_k c_k + L_k mu_k,        h_k = J_k + m_k c_k^2 + L_k^2 mu_k.

The centre of mass of segment ``k`` moves with velocity
``sum_{i<k} L_i f(theta_i) dtheta_i + c_k f(theta_k) dtheta_k``; squaring
and summing, the kinetic energy in absolute angles is
``T = 1/2 dtheta^T H(theta) dtheta`` with

    H_kk = h_k,      H_ik = H_ki = A_ik cos(theta_i - theta_k),   A_ik = L_i s_k  (i < k),

and the gravitational energy (zero hanging straight down) is
``V_g = g sum_k s_k (1 - cos theta_k)``. The Euler-Lagrange equations in
absolute angles are (``d/dt dH/d(dtheta)`` and ``dT/dtheta`` leave only the
centrifugal terms; the Coriolis parts cancel in a planar chain)

    sum_k H_ik ddtheta_k + sum_{k != i} A_ik sin(theta_i - theta_k) dtheta_k^2
        + g s_i sin theta_i = tau_theta_i .

Joint torques ``tau_k`` (muscles, damping, springs, limits: generalised
forces of the joint angles ``q``) act on the absolute angles as
``tau_theta_i = tau_i - tau_{i+1}`` (joint ``i + 1`` pushes back on segment
``i``), since ``theta = S q`` with ``S`` lower-triangular ones and the
generalised forces transform with ``S^T``. The joint accelerations are then
``ddq_1 = ddtheta_1`` and ``ddq_k = ddtheta_k - ddtheta_{k-1}``. In joint
angles the mass matrix is ``M(q) = S^T H S`` (for the prediction's
linearisation, :meth:`Chain.mass_matrix`).

Passive joint torques: viscous damping ``-b dq``, an optional linear spring
``-k (q - q_rest)`` (energy ``k (q - q_rest)^2 / 2``) and optional smooth
joint limits: beyond ``hi`` the torque is ``-k_lim (q - hi)^2`` (energy
``k_lim (q - hi)^3 / 3``), below ``lo`` it is ``+k_lim (lo - q)^2``. The
limit torque, its derivative and the energy are continuous (the right-hand
side stays C^1 for the solver) and conservative, so the energy balance of a
run closes with it.

Two forms, one law
------------------
:meth:`Chain.accelerations` is the NumPy statement of the equations for any
``n`` (tests, post-processing). :meth:`Chain.dynamics_law` returns the fast
scalar form the simulator calls (:mod:`reflexlite.bodies.scalar`): closed
form for one segment and the 2x2 solve by Cramer's rule for two, small NumPy
for more. Both take the kinematics from
:func:`~reflexlite.bodies.kinematics.frames`, the one implementation of the
chain's geometry, shared with the muscle paths (:mod:`reflexlite.bodies.paths`);
the scalar forms are checked against it (``tests/test_bodies_chain.py``).
The segments and joints themselves are :mod:`reflexlite.bodies.parts`.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from . import scalar
from .energy import ChainEnergy
from .kinematics import frames
from .parts import PELVIS, Joint, Segment

# Every bad input raises ValueError, even a wrong type (the package's convention).
# ruff: noqa: TRY004

__all__ = ["Chain"]


@dataclass(frozen=True)
class Chain(ChainEnergy):  # dataclass fields: numpydoc ignore=PR02
    """A serial chain of segments on hinges, hanging from a fixed pelvis.

    Its energies, static torques and hanging posture are the methods of
    :class:`~reflexlite.bodies.energy.ChainEnergy`.

    Parameters
    ----------
    segments : tuple of Segment
        Proximal first.
    joints : tuple of Joint
        ``joints[k]`` at the proximal end of ``segments[k]``.
    """

    segments: tuple
    joints: tuple

    def __post_init__(self):
        segs, joints = tuple(self.segments), tuple(self.joints)
        if not segs:
            raise ValueError("segments must hold at least one Segment")
        if len(joints) != len(segs):
            raise ValueError(f"joints must hold one Joint per segment ({len(segs)}), got {len(joints)}")
        for k, (s, j) in enumerate(zip(segs, joints)):
            if not isinstance(s, Segment):
                raise ValueError(f"segments[{k}] must be a Segment, got {s!r}")
            if not isinstance(j, Joint):
                raise ValueError(f"joints[{k}] must be a Joint, got {j!r}")
        for what, names in (("segment", [s.name for s in segs]), ("joint", [j.name for j in joints])):
            if len(set(names)) != len(names):
                raise ValueError(f"{what} names must be unique, got {names}")
        object.__setattr__(self, "segments", segs)
        object.__setattr__(self, "joints", joints)

    # -- structure ----------------------------------------------------------------------

    @property
    def n_joints(self):  # property: numpydoc ignore=RT01
        """Number of joints (= segments)."""
        return len(self.segments)

    @property
    def frame_names(self):  # property: numpydoc ignore=RT01
        """``("pelvis", segment names...)``: frame ``k`` is segment ``k``."""
        return (PELVIS,) + tuple(s.name for s in self.segments)

    def frame_index(self, name):
        """Index of a frame by name (0 for the pelvis).

        Parameters
        ----------
        name : str
            ``"pelvis"`` or a segment's name.

        Returns
        -------
        int
            The frame's index in :attr:`frame_names`.

        Raises
        ------
        ValueError
            If no frame has that name.
        """
        try:
            return self.frame_names.index(name)
        except ValueError:
            raise ValueError(f"unknown frame {name!r}; frames: {', '.join(self.frame_names)}") from None

    @property
    def lengths(self):  # property: numpydoc ignore=RT01
        """Segment lengths, proximal first."""
        return tuple(s.length for s in self.segments)

    def _moments(self):
        # first moments s_k and diagonal inertias h_k about each joint (module docstring)
        segs = self.segments
        beyond = [sum(s.mass for s in segs[k + 1:]) for k in range(len(segs))]
        first = [s.mass * s.com + s.length * mu for s, mu in zip(segs, beyond)]
        diag = [s.own_joint_inertia + s.length**2 * mu for s, mu in zip(segs, beyond)]
        return first, diag

    @property
    def first_moments(self):  # property: numpydoc ignore=RT01
        """``s_k = m_k c_k + L_k (m_{k+1} + ... + m_n)`` in kg m."""
        return tuple(self._moments()[0])

    @property
    def joint_inertias(self):  # property: numpydoc ignore=RT01
        """``h_k = J_k + m_k c_k^2 + L_k^2 (m_{k+1} + ... + m_n)`` in kg m^2.

        The diagonal of the mass matrix ``H`` in absolute angles.
        """
        return tuple(self._moments()[1])

    # -- array forms (NumPy) ------------------------------------------------------------

    def _q(self, q):
        q = np.asarray(q, dtype=float)
        if q.shape[:1] != (self.n_joints,):
            raise ValueError(f"q must have {self.n_joints} rows (one per joint), got shape {q.shape}")
        return q

    def frames(self, q):
        """:func:`frames` on arrays.

        Parameters
        ----------
        q : array_like, shape (n,) or (n, T)
            Joint angles (rad).

        Returns
        -------
        list of tuple
            ``n + 1`` frames ``(cos, sin, x, y)``, pelvis first, each entry a
            float or an array of shape ``(T,)``.

        Raises
        ------
        ValueError
            If ``q`` does not have one row per joint.
        """
        return frames(list(self._q(q)), self.lengths, np.cos, np.sin)

    def joint_positions(self, q):
        """World positions of the joints and the chain's end.

        Parameters
        ----------
        q : array_like, shape (n,) or (n, T)
            Joint angles (rad).

        Returns
        -------
        ndarray, shape (n + 1, 2) or (n + 1, 2, T)
            ``(x, y)`` in m of joint 1 .. n, then of the distal end.
        """
        f = self.frames(q)[1:]
        end = (f[-1][2] + self.lengths[-1] * f[-1][1], f[-1][3] - self.lengths[-1] * f[-1][0])
        return np.array([(x, y) for (_, _, x, y) in f] + [end])

    def point_position(self, frame, point, q):
        """World position of ``point`` fixed in ``frame`` (name or index) at ``q``.

        Parameters
        ----------
        frame : str or int
            The frame's name or index (0: the pelvis).
        point : tuple of float
            Pelvis points are world ``(x, y)``; segment points ``(u, v)``
            (module docstring), in m.
        q : array_like, shape (n,) or (n, T)
            Joint angles (rad).

        Returns
        -------
        tuple
            World ``(x, y)`` in m, floats or arrays of shape ``(T,)``.
        """
        k = frame if isinstance(frame, int) else self.frame_index(frame)
        c, s, px, py = self.frames(q)[k]
        u, v = point if k else (point[0], -point[1])
        return px + u * c + v * s, py + u * s - v * c

    def mass_matrix(self, q):
        """Mass matrix ``M(q) = S^T H S`` in joint angles, for one posture ``q``.

        Parameters
        ----------
        q : array_like, shape (n,)
            Joint angles (rad).

        Returns
        -------
        ndarray, shape (n, n)
            Symmetric positive definite, kg m^2.

        Raises
        ------
        ValueError
            If ``q`` is not one posture of shape ``(n,)``.
        """
        q = self._q(q)
        if q.ndim != 1:
            raise ValueError(f"q must be one posture of shape ({self.n_joints},), got {q.shape}")
        H = self._absolute_mass_matrix(np.cumsum(q))
        S = np.tril(np.ones((self.n_joints, self.n_joints)))
        return S.T @ H @ S

    def _coupling(self):
        # A_ik = L_min(i,k) s_max(i,k) off the diagonal, 0 on it
        first, _ = self._moments()
        n = self.n_joints
        i, k = np.meshgrid(np.arange(n), np.arange(n), indexing="ij")
        A = np.array(self.lengths)[np.minimum(i, k)] * np.array(first)[np.maximum(i, k)]
        np.fill_diagonal(A, 0.0)
        return A

    def _absolute_mass_matrix(self, theta):
        H = self._coupling() * np.cos(theta[:, None] - theta[None, :])
        H[np.diag_indices(self.n_joints)] = self._moments()[1]
        return H

    def accelerations(self, q, dq, tau, gravity):
        """Joint accelerations (rad/s^2) for one state, NumPy statement of the equations of motion.

        Parameters
        ----------
        q, dq : array_like, shape (n,)
            Joint angles and speeds.
        tau : array_like, shape (n,)
            Joint torques from outside the chain (muscles), N m.
        gravity : float
            m/s^2.

        Returns
        -------
        ndarray, shape (n,)
            Joint accelerations in rad/s^2.
        """
        q, dq, tau = self._q(q), self._q(dq), self._q(tau)
        theta, w = np.cumsum(q), np.cumsum(dq)
        first, _ = self._moments()
        H = self._absolute_mass_matrix(theta)
        joint = tau + np.array([j.torque_law()(q[k], dq[k]) for k, j in enumerate(self.joints)])
        tau_theta = joint - np.append(joint[1:], 0.0)
        # the off-diagonal part of H with cos replaced by sin gives the centrifugal terms
        centrifugal = (self._coupling() * np.sin(theta[:, None] - theta[None, :])) @ (w * w)
        rhs = tau_theta - centrifugal - gravity * np.array(first) * np.sin(theta)
        ddtheta = np.linalg.solve(H, rhs)
        return np.diff(ddtheta, prepend=0.0)

    # -- the fast scalar forms (reflexlite.bodies.scalar) ---------------------------------

    def frames_law(self):
        """:func:`frames` for floats, written out for one and two segments.

        Returns
        -------
        callable
            ``kin(q_1, ..., q_n) -> F``, the frames of :func:`frames`.
        """
        return scalar.frames_law(self.lengths, frames)

    def passive_law(self, gravity):
        """The passive joint law of a one-segment chain (:func:`reflexlite.bodies.scalar.passive_law`).

        Parameters
        ----------
        gravity : float
            Gravitational acceleration in m/s^2.

        Returns
        -------
        tuple
            ``(passive(F, q, w), 1 / h_1)``: the passive torque law in N m
            and the inverse joint inertia in 1/(kg m^2).

        Raises
        ------
        ValueError
            If the chain has more than one segment.
        """
        if self.n_joints != 1:
            raise ValueError(f"passive_law is for one segment, this chain has {self.n_joints}")
        first, diag = self._moments()
        return scalar.passive_law(gravity * first[0], 1.0 / diag[0], self.joints[0])

    def dynamics_law(self, gravity):
        """The fast scalar form of :meth:`accelerations`, for the right-hand side.

        Parameters
        ----------
        gravity : float
            Gravitational acceleration in m/s^2.

        Returns
        -------
        callable
            ``acc(F, q_1..q_n, w_1..w_n, tau_1..tau_n) -> tuple`` of the
            joint accelerations, from the frames ``F`` (:func:`frames` at
            ``q``), the joint angles, speeds and external joint torques
            (muscles), all floats.
        """
        first, diag = self._moments()
        if self.n_joints == 1:
            passive, inv_h = self.passive_law(gravity)

            def acc(F, q, w, tau):
                return ((passive(F, q, w) + tau) * inv_h,)

            return acc
        if self.n_joints == 2:
            return scalar.two_link(gravity, first, diag, self.lengths[0], self.joints)
        return scalar.n_link(gravity, first, diag, self._coupling(), self.joints)
