"""The chain's fast scalar forms: kinematics and dynamics on Python floats, for the right-hand side.

With a dozen states, scalar arithmetic is several times faster than small
NumPy arrays (:mod:`reflexlite.model`). These are the equations of
:mod:`reflexlite.bodies.chain` written out: the kinematics for one and two
segments, the passive joint torque with branches instead of the operator
form arrays need (:meth:`~reflexlite.bodies.parts.Joint.torque_law`, two to
three times slower on floats), the 2x2 mass-matrix solve by Cramer's rule,
and small NumPy for longer chains. ``tests/test_bodies_chain.py`` checks
each against the NumPy statement.
"""

from __future__ import annotations

import math

import numpy as np

_PELVIS_FRAME = (1.0, 0.0, 0.0, 0.0)


def frames_law(lengths, general):
    """``kin(q_1, ..., q_n) -> F``: :func:`~reflexlite.bodies.kinematics.frames` for floats.

    Parameters
    ----------
    lengths : sequence of float
        Segment lengths in m, proximal first.
    general : callable
        ``general(q, lengths)``, the frames of any chain
        (:func:`~reflexlite.bodies.kinematics.frames`), for more than two segments.

    Returns
    -------
    callable
        ``kin(q_1, ..., q_n)``: the ``n + 1`` frames ``(cos, sin, x, y)``,
        pelvis first, written out for one and two segments.
    """
    cos, sin = math.cos, math.sin
    if len(lengths) == 1:
        return lambda q1: (_PELVIS_FRAME, (cos(q1), sin(q1), 0.0, 0.0))
    if len(lengths) == 2:
        l1 = lengths[0]

        def kin(q1, q2):
            c1, s1 = cos(q1), sin(q1)
            theta = q1 + q2
            return (_PELVIS_FRAME, (c1, s1, 0.0, 0.0), (cos(theta), sin(theta), l1 * s1, -l1 * c1))

        return kin
    return lambda *q: general(q, lengths)


def _passive_constants(joint):
    lo, hi = joint.limits if joint.limits is not None else (-math.inf, math.inf)
    return joint.damping, joint.stiffness, joint.rest_angle, lo, hi, joint.limit_stiffness


def passive_law(gs, inv_h, joint):
    """One segment: its passive torque and ``1 / h_1``, for a right-hand side in the hip model's order.

    Parameters
    ----------
    gs : float
        ``g s_1`` (N m).
    inv_h : float
        ``1 / h_1`` (1 / (kg m^2)).
    joint : Joint

    Returns
    -------
    passive : callable
        ``passive(F, q, w)``: gravity, damping, spring and limits, N m, summed
        in the hip's order (``-m g c sin q - b w``, then the rest), so that
        subtracting the muscles' torques and multiplying by ``1 / h_1`` is
        the hip's arithmetic bit for bit (``tests/hip_oracle.py``).
    inv_h : float
    """
    b, k, q0, lo, hi, kl = _passive_constants(joint)

    def passive(F, q, w):
        t = -gs * F[1][1] - b * w
        if k:
            t -= k * (q - q0)
        if q > hi:
            t -= kl * (q - hi) * (q - hi)
        elif q < lo:
            t += kl * (lo - q) * (lo - q)
        return t

    return passive, inv_h


def two_link(gravity, first, diag, length1, joints):
    """``acc(F, q1, q2, w1, w2, tau1, tau2) -> (ddq1, ddq2)`` of a two-segment chain.

    Parameters
    ----------
    gravity : float
    first, diag : sequence of float
        ``s_k`` and ``h_k`` (:mod:`reflexlite.bodies.chain`).
    length1 : float
        The first segment's length.
    joints : sequence of Joint

    Returns
    -------
    callable
        ``acc(F, q1, q2, w1, w2, tau1, tau2) -> (ddq1, ddq2)``: the joint
        accelerations in rad/s^2 from the frames ``F``, the joint angles,
        speeds and external joint torques, all floats.
    """
    gs1, gs2 = gravity * first[0], gravity * first[1]
    h11, h22 = diag
    a = length1 * first[1]  # A_12 = L_1 s_2
    (b1, k1, r1, lo1, hi1, kl1), (b2, k2, r2, lo2, hi2, kl2) = (_passive_constants(j) for j in joints)

    def acc(F, q1, q2, w1, w2, tau1, tau2):
        t1 = tau1 - b1 * w1 - k1 * (q1 - r1)
        if q1 > hi1:
            t1 -= kl1 * (q1 - hi1) * (q1 - hi1)
        elif q1 < lo1:
            t1 += kl1 * (lo1 - q1) * (lo1 - q1)
        t2 = tau2 - b2 * w2 - k2 * (q2 - r2)
        if q2 > hi2:
            t2 -= kl2 * (q2 - hi2) * (q2 - hi2)
        elif q2 < lo2:
            t2 += kl2 * (lo2 - q2) * (lo2 - q2)
        c1, s1 = F[1][0], F[1][1]
        c2, s2 = F[2][0], F[2][1]
        w_abs2 = w1 + w2
        cd = c1 * c2 + s1 * s2  # cos(theta_1 - theta_2)
        sd = s1 * c2 - c1 * s2  # sin(theta_1 - theta_2)
        # absolute-angle torques: the knee pushes back on the thigh
        e1 = t1 - t2 - a * sd * w_abs2 * w_abs2 - gs1 * s1
        e2 = t2 + a * sd * w1 * w1 - gs2 * s2
        h12 = a * cd
        inv = 1.0 / (h11 * h22 - h12 * h12)
        dd1 = (h22 * e1 - h12 * e2) * inv
        return dd1, (h11 * e2 - h12 * e1) * inv - dd1

    return acc


def n_link(gravity, first, diag, coupling, joints):
    """``acc(F, q_1..q_n, w_1..w_n, tau_1..tau_n) -> tuple`` of any chain, with small NumPy.

    Parameters
    ----------
    gravity : float
        Gravitational acceleration in m/s^2.
    first, diag : sequence of float
        ``s_k`` and ``h_k`` (:mod:`reflexlite.bodies.chain`).
    coupling : ndarray, shape (n, n)
        The matrix ``A_ik`` (zero diagonal) of :mod:`reflexlite.bodies.chain`.
    joints : sequence of Joint
        The chain's joints, proximal first.

    Returns
    -------
    callable
        ``acc(F, *q_w_tau) -> tuple`` of the ``n`` joint accelerations in
        rad/s^2, from the frames ``F`` and the joint angles, speeds and
        external joint torques, all floats.
    """
    n = len(joints)
    gs = gravity * np.array(first)
    A = coupling
    di = np.diag_indices(n)
    passive = [j.torque_law() for j in joints]

    def acc(F, *qwt):
        q, w, tau = qwt[:n], qwt[n : 2 * n], qwt[2 * n :]
        c = np.array([f[0] for f in F[1:]])
        s = np.array([f[1] for f in F[1:]])
        H = A * (np.outer(c, c) + np.outer(s, s))  # cos(theta_i - theta_k)
        H[di] = diag
        sin_d = np.outer(s, c) - np.outer(c, s)  # sin(theta_i - theta_k)
        joint = np.array([tau[k] + passive[k](q[k], w[k]) for k in range(n)])
        wa = np.cumsum(w)
        rhs = joint - np.append(joint[1:], 0.0) - (A * sin_d) @ (wa * wa) - gs * s
        return tuple(np.diff(np.linalg.solve(H, rhs), prepend=0.0).tolist())

    return acc
