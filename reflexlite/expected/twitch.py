"""One twitch of one muscle from rest, through the full nonlinear limb and muscle laws.

The linear prediction (:mod:`reflexlite.expected.linear`) replaces a twitch
by a constant 1 N tension. A thesis twitch (activation 2 for 0.5 s) is far
from that: the Hill muscle's force halves at a few cm/s of shortening (its
force-velocity term is quadratic in the speed, so it has no linear part at
rest), and an ECCEROBOT twitch is a motor current winding a spool. Where a
length response is a near-cancellation of a joint's own torque and the
coupling from the other joint (a hip muscle's length during a knee
muscle's twitch), the force profile decides its sign. This module runs the
twitch itself: the limb's right-hand side (:meth:`~reflexlite.bodies.limb.Limb.rhs`)
with the muscle laws' kernels, from the rest state, integrated with
:func:`scipy.integrate.solve_ivp` (LSODA, tight tolerances), restarted where
the activation switches off. No noise, no learner: what the sensors would
read.
"""

from __future__ import annotations

import numpy as np
from scipy.integrate import solve_ivp

from ..bodies.paths import path_law
from ..model.ode import limb_rhs

_RTOL, _ATOL = 1e-9, 1e-12


def rest_state(limb, laws, q_rest):
    """``[q*, 0, muscle states at rest]`` and each law's state offset.

    Parameters
    ----------
    limb : Limb
        The limb.
    laws : list
        The bound laws of its muscles then externals
        (:func:`~reflexlite.expected.linear.bound_laws`).
    q_rest : sequence of float
        Rest posture (rad), one angle per joint.

    Returns
    -------
    y : ndarray
        The limb's state at rest: joint angles, zero speeds, then every
        law's initial state.
    offsets : list of int
        Index in ``y`` of each law's first state.
    """
    n = limb.chain.n_joints
    y, offsets = [*q_rest, *([0.0] * n)], []
    for law in laws:
        offsets.append(len(y))
        y += list(law.initial_state())
    return np.array(y, dtype=float), offsets


def twitch_states(limb, gravity, laws, q_rest, muscle, amplitude, duration, times):
    """States of a limb at ``times`` after muscle ``muscle`` twitches from rest.

    Parameters
    ----------
    limb : Limb
    gravity : float
    laws : list
        The bound laws of :func:`~reflexlite.expected.linear.bound_laws`.
    q_rest : ndarray
        Rest posture (:func:`~reflexlite.expected.linear.rest_posture`).
    muscle : str
        One of ``limb.all_names``.
    amplitude, duration : float
        Activation and length (s) of the twitch, which starts at 0.
    times : sequence of float
        Non-negative, increasing.

    Returns
    -------
    ndarray, shape (len(times), n_states)
    """
    y0, offsets = rest_state(limb, laws, q_rest)
    k = limb.all_names.index(muscle)

    def rhs(activation):
        kernels = [law.kernel(activation if j == k else 0.0, off)
                   for j, (law, off) in enumerate(zip(laws, offsets))]
        return limb_rhs(limb, gravity, kernels, len(y0))

    times = np.asarray(times, dtype=float)
    out = np.empty((len(times), len(y0)))
    out[times == 0.0] = y0
    y, t0 = y0, 0.0
    for t1, activation in ((duration, amplitude), (max(duration, times.max()), 0.0)):
        pick = (times > t0) & (times <= t1)
        if t1 > t0:
            t_eval = np.unique(np.append(times[pick], t1))
            sol = solve_ivp(rhs(activation), (t0, t1), y, method="LSODA", rtol=_RTOL, atol=_ATOL,
                            t_eval=t_eval)
            if not sol.success:
                raise RuntimeError(f"twitch of {muscle}: the solver failed on [{t0}, {t1}] s: {sol.message}")
            out[pick] = sol.y[:, np.searchsorted(t_eval, times[pick])].T
            y, t0 = sol.y[:, -1], t1
    return out


def sensor_readings(limb, laws, states, activation, muscle):
    """Lengths (m) and forces (N) of the limb's muscles at the given states.

    ``activation`` is the activation of ``muscle`` in effect over the
    interval before each reading (the simulator's sample-and-hold
    convention: a force sample shows the command applied since the previous
    sample), one value per state.

    Parameters
    ----------
    limb : Limb
        The limb.
    laws : list
        The bound laws of its muscles then externals
        (:func:`~reflexlite.expected.linear.bound_laws`).
    states : ndarray, shape (T, n_states)
        Limb states, as :func:`twitch_states` returns them.
    activation : ndarray, shape (T,)
        The activation of ``muscle`` before each reading.
    muscle : str
        The muscle that twitches; the others read at activation 0.

    Returns
    -------
    lengths, forces : ndarray, shape (m, T)
        Path lengths in m and forces in N of the limb's ``m`` own muscles.
    """
    chain = limb.chain
    n = chain.n_joints
    _, offsets = rest_state(limb, laws, np.zeros(n))
    F = chain.frames(states[:, :n].T)
    w = states[:, n : 2 * n].T
    lengths, forces = [], []
    for name, law, off in zip(limb.muscle_names, laws, offsets):
        length, grad = path_law(limb.path(name), chain)(F)
        speed = sum(g * wk for g, wk in zip(grad, w))
        force = law.force(activation if name == muscle else 0.0, length, speed, states.T, off)
        lengths.append(np.broadcast_to(length, (len(states),)))
        forces.append(np.broadcast_to(force, (len(states),)))
    return np.array(lengths), np.array(forces)
