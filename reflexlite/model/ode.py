"""The body's ODE: the state, the equations of motion with muscles, and the right-hand side.

State
-----
A limb's state is ``y = [q_1..q_n, dq_1..dq_n, s]``: its joint angles and
speeds, then the internal states ``s`` of its muscles' laws, muscle by
muscle (an ECCEROBOT actuator's spool angle and speed, ``phi`` and ``w``; a
physiological muscle's activation; none for a Hill muscle). The limbs share
nothing but gravity (the pelvis is fixed), so each limb is an ODE of its own;
a body's state is its limbs' joint angles and speeds, limb by limb, then all
their muscle states (:class:`~reflexlite.model.body_model.BodyModel`, which names every
component: ``q_R, dq_R, q_L, dq_L, phi_RQ, w_RQ, ...``).

Equations
---------
For fixed activations, every muscle ``m`` of the limb (its own muscles and
the external ones) has a path of length ``l_m(q)`` with moment arms
``r_m = -dl_m/dq`` (:mod:`reflexlite.bodies.paths`) and a tension

    F_m = F_m(l_m, dl_m/dt, s_m),      dl_m/dt = -r_m . dq,

from its law (:mod:`reflexlite.muscles`: the Hill muscle's eq. 1, the
ECCEROBOT actuator's eqs. 2-5, which also give ``ds_m/dt``). The joint
torques are the passive ones of the joints plus the muscles', and the chain's
equations of motion (Lagrange, derived in :mod:`reflexlite.bodies.chain`)
give the accelerations:

    M(q) ddq = tau_passive(q, dq) - G(q) - C(q, dq) + sum_m F_m r_m(q),

so that ``y' = f(t, y) = [dq, ddq, ds/dt]``. For the thesis's hip (one
hinge per leg) this is ``I ddq = -m g c sin q - b dq + sum_m F_m r_m(q)``,
with ``I`` the thigh's inertia about the hip.

The right-hand side
-------------------
:func:`limb_step` builds ``f`` once per set of activations as an in-place
step over Python lists, ``step(y, dy)``: a closure over scalar constants
(the joint angles to the paths' lengths and moment arms, the muscle laws'
kernels to their forces, the torques to accelerations). With a dozen states,
scalar arithmetic is several times faster than small-array NumPy.
:func:`assemble` picks the form by the number of joints, so that the hip and
the leg run without inner loops over joints; every law is written once, in
:mod:`reflexlite.bodies` and :mod:`reflexlite.muscles`, and only assembled
here. :func:`limb_rhs` wraps a step as the ``f(t, y)`` of
:func:`scipy.integrate.odeint` and :func:`scipy.integrate.solve_ivp`;
:class:`~reflexlite.model.body_model.BodyModel` binds a body's muscle laws to their
activations and calls these (:meth:`~reflexlite.model.body_model.BodyModel.rhs`,
:meth:`~reflexlite.model.body_model.BodyModel.limb_rhs`).
"""

from __future__ import annotations

import math

import numpy as np

from ..bodies.paths import angle_law, path_law


def limb_rhs(limb, gravity, kernels, n_states=None, *, reuse=False):
    """Right-hand side ``f(t, y)`` of one limb alone, for fixed muscle laws.

    Parameters
    ----------
    limb : Limb
        The limb (:class:`~reflexlite.bodies.limb.Limb`).
    gravity : float
        m/s^2.
    kernels : sequence of callable
        One per muscle in the limb's ``all_names`` order: ``k(length, speed,
        y, dy) -> force`` (N), the muscle-law kernel (:mod:`reflexlite.muscles`)
        bound to this limb's state (its internal states at offsets ``>= 2 n``).
    n_states : int, optional
        Length of the limb's state; default ``2 n`` (no muscle states).
    reuse : bool
        Allow ``f`` to return one ndarray that it overwrites at every
        call, for a caller that copies the result before calling again
        (:func:`scipy.integrate.odeint` does). It does so where the limb
        has no muscle states: two stores into an array cost less than
        turning a new list into one; with muscle states, a list is cheaper.

    Returns
    -------
    callable
        ``f(t, y) -> list`` (or the reused ndarray): ``y`` is ``[q, dq,
        muscle states]`` (an ndarray or a list).

    Raises
    ------
    ValueError
        If ``n_states`` is below ``2 n``, or the kernels are not one per muscle.
    """
    n = limb.chain.n_joints
    n_states = 2 * n if n_states is None else int(n_states)
    if n_states < 2 * n:
        raise ValueError(f"n_states must be at least 2 n = {2 * n}, got {n_states}")
    step = limb_step(limb, gravity, kernels)
    if reuse and n_states == 2 * n:
        out = np.zeros(n_states)

        def f(t, y):
            try:
                y = y.tolist()
            except AttributeError:  # a list or a tuple (a try costs nothing when it passes)
                y = list(y)
            step(y, out)
            return out

        return f

    def f(t, y):
        try:
            y = y.tolist()
        except AttributeError:  # a list or a tuple
            y = list(y)
        dy = [0.0] * n_states
        step(y, dy)
        return dy

    return f


def limb_step(limb, gravity, kernels, index=None):
    """A limb's right-hand side as an in-place step ``step(y, dy)`` on Python lists.

    ``step`` reads the joint angles and speeds at ``index`` of ``y`` (and the
    muscles' own states where the kernels were bound), writes their
    derivatives at the same places of ``dy`` and returns nothing: several
    limbs' steps then fill one state vector of a whole body without copying
    (:meth:`reflexlite.model.body_model.BodyModel.rhs`).

    Parameters
    ----------
    limb : Limb
        The limb.
    gravity : float
        m/s^2.
    kernels : sequence of callable
        As for :func:`limb_rhs`, bound at the offsets of the muscles' states in ``y``.
    index : sequence of int, optional
        Positions of ``q_1..q_n, dq_1..dq_n`` in ``y``; default ``0..2n-1``.

    Returns
    -------
    callable
        ``step(y, dy)``.

    Raises
    ------
    ValueError
        If ``index`` does not hold ``2 n`` positions or the kernels are not
        one per muscle.
    """
    chain = limb.chain
    n = chain.n_joints
    index = tuple(range(2 * n)) if index is None else tuple(int(i) for i in index)
    if len(index) != 2 * n:
        raise ValueError(f"index must hold 2 n = {2 * n} positions, got {len(index)}")
    kernels = tuple(kernels)
    if len(kernels) != len(limb.all_names):
        raise ValueError(f"kernels must hold one law per muscle ({len(limb.all_names)}), "
                         f"got {len(kernels)}")
    return assemble(chain, [p for _, p in limb.muscles + limb.externals], kernels, gravity, index)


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
        ``step(y, dy)``, as :func:`limb_step` returns it.
    """
    n = chain.n_joints
    if n == 1:
        angle_laws = [angle_law(p, chain) for p in paths]
        joint = chain.joints[0]
        if all(law is not None for law in angle_laws) and not joint.stiffness and joint.limits is None:
            # one joint, no spring or limits, every path from the pelvis to the segment (the
            # thesis's hip): the hip's arithmetic in its order (tests/hip_oracle.py), with the
            # paths' hinge laws; written out for the thesis's four muscles (two and two externals)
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
    # (the same bits, tests/test_model_ode.py) and faster per call without the loop's
    # iteration and unpacking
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
    # the hip's arithmetic in its order (see Chain.passive_law)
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
