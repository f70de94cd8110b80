"""What a body model reads off states: sensor channels, static torques, equilibria.

The model's methods of the same names call these (they keep the model's
module within its size).

One-joint limbs (the hip) in the hip's own arithmetic; longer chains
through :meth:`~reflexlite.bodies.chain.Chain.static_torques`, their
equilibrium by Newton's method from the hanging posture.
"""

from __future__ import annotations

import math

import numpy as np
from scipy.optimize import brentq, root

from ..bodies.linear import jacobian


def channels(model, states, activation):
    """Every output channel at the given states: :meth:`BodyModel.channels`."""
    y = np.asarray(states, dtype=float)
    if y.ndim != 2 or y.shape[0] != model.n_states:
        raise ValueError(f"states must have shape ({model.n_states}, T), got {y.shape}")
    a = model._activations(activation, samples=y.shape[1])
    out = {}
    for limb in model._limbs:
        n = limb.limb.chain.n_joints
        q, w = y[list(limb.kinematics[:n])], y[list(limb.kinematics[n:])]
        frames = limb.limb.chain.frames(q) if any(m.angle is None for m in limb.muscles) else None
        for m in limb.muscles:
            if m.angle is not None:  # the hip's path law, as the right-hand side evaluates it
                length, dlength = m.angle(np.cos(q[0]), np.sin(q[0]))
                speed = dlength * w[0]
            else:
                length, grad = m.path(frames)
                speed = sum(g * wk for g, wk in zip(grad, w))
            force = m.law.force(a[m.column], length, speed, y, m.offset)
            out[f"F_{m.name}"] = force * np.ones(y.shape[1])
            out[f"L_{m.name}"] = length * np.ones(y.shape[1])
    for k, name in enumerate(model.state_names):
        out[name] = y[k]
    return out


def static_torque(model, limb, q, activation):
    """Net joint torque (N m) on ``limb`` (a model's limb) held at ``q``: :meth:`BodyModel.static_torque`."""
    a = model._activations(activation)
    y = model._held(a)
    chain = limb.limb.chain
    if chain.n_joints == 1:
        q = float(q)
        c, s_ = math.cos(q), math.sin(q)
        torque = -model.body.gravity * chain.first_moments[0] * s_
        joint = chain.joints[0]
        if joint.stiffness or joint.limits is not None:
            torque += float(joint.torque_law()(q, 0.0))
        for m in limb.muscles:
            if m.angle is not None:
                length, dlength = m.angle(c, s_)
            else:
                length, (dlength,) = m.path(chain.frames_law()(q))
            torque -= m.law.force(a[m.column], length, 0.0, y, m.offset) * dlength
        return float(torque)
    q = np.asarray(q, dtype=float)
    if q.shape != (chain.n_joints,):
        raise ValueError(f"q must have shape ({chain.n_joints},) for limb {limb.side!r}, got {q.shape}")
    torque = chain.static_torques(q, model.body.gravity)
    length_grad = [m.path(chain.frames_law()(*q.tolist())) for m in limb.muscles]
    for m, (length, grad) in zip(limb.muscles, length_grad):
        torque = torque - float(m.law.force(a[m.column], length, 0.0, y, m.offset)) * np.array(grad)
    return torque


def equilibrium(model, activation, bracket):
    """Static state under constant activations: :meth:`BodyModel.equilibrium`."""
    a = np.zeros(len(model.names.actuators)) if activation is None else activation
    values = model._activations(a)
    y = model._held(values)
    for limb in model._limbs:
        side, n = limb.side, limb.limb.chain.n_joints
        if n == 1:
            lo, hi = model.static_torque(side, -bracket, a), model.static_torque(side, bracket, a)
            if lo * hi > 0:
                raise ValueError(
                    f"activation: no equilibrium of leg {side} within +-{bracket} rad "
                    f"(torques {lo:.3g} and {hi:.3g} N m at the ends)"
                )
            y[limb.kinematics[0]] = brentq(lambda q, side=side: model.static_torque(side, q, a),
                                           -bracket, bracket, xtol=1e-14)
            continue
        q = _root(lambda q, limb=limb: static_torque(model, limb, q, a),
                  limb.limb.chain.hanging_posture(model.body.gravity))
        if q is None:
            raise ValueError(f"activation: no equilibrium of limb {side} near its hanging posture")
        y[list(limb.kinematics[:n])] = q
    return y


def static_stiffness(model, limb, q, activation):
    """``-d(static torque)/dq`` (N m/rad) of ``limb`` at ``q``: :meth:`BodyModel.static_stiffness`."""
    n = limb.limb.chain.n_joints

    def torque(x):  # a float for one joint
        return np.atleast_1d(static_torque(model, limb, x if n > 1 else x[0], activation))

    return -jacobian(torque, np.atleast_1d(np.asarray(q, dtype=float)))


def _root(torque, q):
    # Newton's method from q (the hanging posture, which is close), backtracking until the residual
    # falls; MINPACK's hybr after it, judged by the residual (it scales its first step by |q|)
    for _ in range(50):
        residual = torque(q)
        if np.max(np.abs(residual)) < 1e-12:
            return q
        step = np.linalg.solve(jacobian(torque, q), residual)
        scale = 1.0
        while scale > 1e-4 and np.max(np.abs(torque(q - scale * step))) >= np.max(np.abs(residual)):
            scale *= 0.5
        q = q - scale * step
    sol = root(torque, q, jac=lambda x: jacobian(torque, x), method="hybr", tol=1e-12)
    return sol.x if np.max(np.abs(torque(sol.x))) <= 1e-9 else None
