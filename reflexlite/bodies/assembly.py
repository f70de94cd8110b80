"""A limb's right-hand side assembled from its laws, specialised by the number of joints.

:meth:`reflexlite.bodies.limb.Limb.rhs_step` validates its arguments and
calls :func:`assemble`, which picks one of the forms below so that the common
cases (the hip, the leg) run without inner loops over joints. Each is an
in-place step over Python lists at given positions: it reads the joint
angles and speeds of ``y``, sums every muscle's torque from its path law
and its kernel, and writes the derivatives into ``dy``. Built once per set
of activations; the closures hold only scalar constants and local names.
"""

from __future__ import annotations

import math

from .paths import angle_law, path_law


def assemble(chain, paths, kernels, gravity, index):
    """The in-place step ``step(y, dy)`` of a chain with muscles on ``paths``, driven by ``kernels``.

    Parameters
    ----------
    chain : Chain
        The limb's segments and joints.
    paths : sequence of MusclePath
        One per muscle, in the order of ``kernels``.
    kernels : tuple of callable
        The muscles' bound kernels ``k(length, speed, y, dy) -> force``.
    gravity : float
        Gravitational acceleration in m/s^2.
    index : tuple of int
        Positions of ``q_1..q_n, dq_1..dq_n`` in ``y``.

    Returns
    -------
    callable
        ``step(y, dy)``, as :meth:`~reflexlite.bodies.limb.Limb.rhs_step` returns it.
    """
    n = chain.n_joints
    if n == 1:
        angle_laws = [angle_law(p, chain) for p in paths]
        joint = chain.joints[0]
        if all(law is not None for law in angle_laws) and not joint.stiffness and joint.limits is None:
            # one joint, no spring or limits, every path from the pelvis to the segment (the
            # thesis's hip): BodyModel's arithmetic in its order, with the angle laws of
            # reflexlite.bodies.hip; written out for the thesis's four muscles (two and two externals)
            (gs,), (h,) = (gravity * s for s in chain.first_moments), chain.joint_inertias
            hip = _step_hip4 if len(paths) == 4 else _step_hip_loop
            return hip(tuple(zip(angle_laws, kernels)), gs, joint.damping, 1.0 / h, *index)
        muscles = tuple(zip((path_law(p, chain) for p in paths), kernels))
        return _step_one(muscles, chain.frames_law(), *chain.passive_law(gravity), *index)
    muscles = tuple(zip((path_law(p, chain) for p in paths), kernels))
    kin, acc = chain.frames_law(), chain.dynamics_law(gravity)
    if n == 2:
        return _step_two(muscles, kin, acc, *index)
    return _step_any(muscles, kin, acc, n, index)


def _step_hip_loop(muscles, gs, b, inv_h, iq, iw):
    cos, sin = math.cos, math.sin

    def step(y, dy):
        q = y[iq]
        w = y[iw]
        c, s = cos(q), sin(q)
        torque = -gs * s - b * w
        for path, kernel in muscles:
            length, dlength = path(c, s)
            torque -= kernel(length, dlength * w, y, dy) * dlength
        dy[iq] = w
        dy[iw] = torque * inv_h

    return step


def _step_hip4(muscles, gs, b, inv_h, iq, iw):
    # _step_hip_loop written out for four muscles: the same operations in the same order
    # (the same bits, tests/test_bodies_assembly.py), 10 % less time per call without the
    # loop's iteration and unpacking
    cos, sin = math.cos, math.sin
    (p1, k1), (p2, k2), (p3, k3), (p4, k4) = muscles

    def step(y, dy):
        q = y[iq]
        w = y[iw]
        c, s = cos(q), sin(q)
        torque = -gs * s - b * w
        length, dlength = p1(c, s)
        torque -= k1(length, dlength * w, y, dy) * dlength
        length, dlength = p2(c, s)
        torque -= k2(length, dlength * w, y, dy) * dlength
        length, dlength = p3(c, s)
        torque -= k3(length, dlength * w, y, dy) * dlength
        length, dlength = p4(c, s)
        torque -= k4(length, dlength * w, y, dy) * dlength
        dy[iq] = w
        dy[iw] = torque * inv_h

    return step


def _step_one(muscles, kin, passive, inv_h, iq, iw):
    # the hip model's arithmetic in its order (see Chain.passive_law)
    def step(y, dy):
        q, w = y[iq], y[iw]
        F = kin(q)
        torque = passive(F, q, w)
        for path, kernel in muscles:
            length, (g,) = path(F)
            torque -= kernel(length, g * w, y, dy) * g
        dy[iq] = w
        dy[iw] = torque * inv_h

    return step


def _step_two(muscles, kin, acc, i1, i2, j1, j2):
    def step(y, dy):
        q1, q2, w1, w2 = y[i1], y[i2], y[j1], y[j2]
        F = kin(q1, q2)
        t1 = t2 = 0.0
        for path, kernel in muscles:
            length, (g1, g2) = path(F)
            force = kernel(length, g1 * w1 + g2 * w2, y, dy)
            t1 -= force * g1
            t2 -= force * g2
        dy[i1], dy[i2] = w1, w2
        dy[j1], dy[j2] = acc(F, q1, q2, w1, w2, t1, t2)

    return step


def _step_any(muscles, kin, acc, n, index):
    iq, iw = index[:n], index[n:]

    def step(y, dy):
        q, w = [y[i] for i in iq], [y[i] for i in iw]
        F = kin(*q)
        tau = [0.0] * n
        for path, kernel in muscles:
            length, g = path(F)
            force = kernel(length, sum(gk * wk for gk, wk in zip(g, w)), y, dy)
            for k in range(n):
                tau[k] -= force * g[k]
        ddq = acc(F, *q, *w, *tau)
        for i, wk in zip(iq, w):
            dy[i] = wk
        for i, ak in zip(iw, ddq):
            dy[i] = ak

    return step
