"""The physiological muscle's law as pure functions: its curves, its activation dynamics, its energy.

The law of :class:`~reflexlite.muscles.physiological.PhysiologicalMuscle`
(its module binds it to a path, and documents its parameters and how a
motor command becomes an excitation).

Geometry (rigid tendon, no pennation). The muscle-tendon path length ``l``
is the tendon's slack length plus the fibre length, so
``l_f = l - tendon_slack_length``; lengths and speeds are normalised by the
optimal fibre length ``l_opt``: ``L = l_f / l_opt`` and ``V = v / (v_max
l_opt)`` with ``v = dl/dt`` the lengthening speed and ``v_max`` the largest
shortening speed in optimal lengths per second.

Force (N), at the attachment points::

    F = F_max * (a * f_L(L) * f_V(V) + f_P(L))

- active force-length (Thelen 2003's Gaussian): ``f_L = exp(-(L - 1)^2 /
  fl_width)``, 1 at the optimal length, rising below it and falling above;
- force-velocity: Hill's hyperbola when shortening, ``f_V = (1 + V) / (1 -
  V / fv_curvature)`` for ``-1 <= V <= 0`` (1 at rest, 0 at ``v_max``, 0
  beyond); when lengthening an exponential approach to the plateau
  ``eccentric_max``, ``f_V = e - (e - 1) exp(-k V)``, ``k`` chosen so that
  the slope is continuous at ``V = 0`` (``k = (1 + 1 / fv_curvature) / (e -
  1)``);
- passive force-length (Thelen 2003): ``f_P = (exp(passive_shape (L - 1) /
  passive_strain) - 1) / (exp(passive_shape) - 1)`` above the optimal
  length, 0 below: 1 (``F_max``) at a strain of ``passive_strain``.

Activation dynamics (first order, separate time constants, as in Winters
and Stark 1985 and MuJoCo without its activation-dependent scaling)::

    da/dt = (u - a) / tau,   tau = tau_act if u > a else tau_deact,

with the excitation ``u`` clipped to [0, 1]: a step from rest rises as ``1 -
exp(-t / tau_act)`` and a release decays as ``exp(-t / tau_deact)``.

The functions use numpy's ``exp`` and arithmetic only, so they take floats
and arrays alike.
"""

from __future__ import annotations

import numpy as np


def _relu(x):
    # max(x, 0) for floats and arrays alike
    return 0.5 * (x + abs(x))


def normalized_length(length, params):
    """Fibre length over the optimal fibre length, ``(l - tendon_slack_length) / l_opt``.

    Parameters
    ----------
    length : float or ndarray
        Path length in m.
    params : PhysiologicalParams
        The muscle's parameters.

    Returns
    -------
    float or ndarray
        The normalised fibre length ``L`` (1 at the optimal length).
    """
    return (length - params.tendon_slack_length) / params.optimal_fiber_length


def normalized_velocity(speed, params):
    """Lengthening speed over the largest shortening speed, ``v / (v_max l_opt)`` (-1 at ``v_max``).

    Parameters
    ----------
    speed : float or ndarray
        Lengthening speed in m/s.
    params : PhysiologicalParams
        The muscle's parameters.

    Returns
    -------
    float or ndarray
        The normalised velocity ``V``.
    """
    return speed / (params.v_max * params.optimal_fiber_length)


def active_force_length(norm_length, params):
    """Active force-length multiplier ``f_L`` (1 at the optimal length).

    Parameters
    ----------
    norm_length : float or ndarray
        :func:`normalized_length`.
    params : PhysiologicalParams
        The muscle's parameters.

    Returns
    -------
    float or ndarray
        ``f_L`` in (0, 1].
    """
    x = norm_length - 1.0
    return np.exp(-(x * x) / params.fl_width)


def force_velocity(norm_velocity, params):
    """Force-velocity multiplier ``f_V``: 0 at or beyond ``v_max``, 1 at rest, up to ``eccentric_max``.

    Parameters
    ----------
    norm_velocity : float or ndarray
        :func:`normalized_velocity`; negative when shortening.
    params : PhysiologicalParams
        The muscle's parameters.

    Returns
    -------
    float or ndarray
        ``f_V`` in [0, ``eccentric_max``).
    """
    # The shortening branch is 1 for V >= 0, the lengthening excess 0 for V <= 0.
    shortening = -_relu(-norm_velocity)  # min(V, 0)
    shortening = -1.0 + _relu(shortening + 1.0)  # clipped at -1: no force faster than v_max
    concentric = (1.0 + shortening) / (1.0 - shortening / params.fv_curvature)
    excess = -(params.eccentric_max - 1.0) * np.expm1(-params.eccentric_rate * _relu(norm_velocity))
    return concentric + excess


def passive_force_length(norm_length, params):
    """Passive force-length multiplier ``f_P``: 0 up to the optimal length, 1 at ``1 + passive_strain``.

    Parameters
    ----------
    norm_length : float or ndarray
        :func:`normalized_length`.
    params : PhysiologicalParams
        The muscle's parameters.

    Returns
    -------
    float or ndarray
        ``f_P >= 0``.
    """
    k = params.passive_shape
    stretch = _relu(norm_length - 1.0)
    return (np.exp(k * stretch / params.passive_strain) - 1.0) / (np.exp(k) - 1.0)


def muscle_force(activation, length, speed, params):
    """Tension of the muscle-tendon unit in N, ``F_max (a f_L f_V + f_P)``.

    Parameters
    ----------
    activation : float or ndarray
        Activation ``a``; values outside [0, 1] are clipped.
    length : float or ndarray
        Muscle-tendon path length in m.
    speed : float or ndarray
        Lengthening speed ``dl/dt`` in m/s.
    params : PhysiologicalParams

    Returns
    -------
    float or ndarray
        Tension ``>= 0``.
    """
    a = 1.0 - _relu(1.0 - _relu(activation))  # clip to [0, 1]
    L = normalized_length(length, params)
    V = normalized_velocity(speed, params)
    active = a * active_force_length(L, params) * force_velocity(V, params)
    return params.f_max * (active + passive_force_length(L, params))


def excitation(command, params):
    """Neural excitation ``u = clip(excitation_gain * command, 0, 1)`` of a motor command.

    Parameters
    ----------
    command : float or ndarray
        The motor command (any sign).
    params : PhysiologicalParams
        The muscle's parameters.

    Returns
    -------
    float or ndarray
        ``u`` in [0, 1].
    """
    u = params.excitation_gain * command
    return 1.0 - _relu(1.0 - _relu(u))


def activation_rate(excitation, activation, params):
    """``da/dt`` of the first-order activation dynamics, in 1/s.

    Parameters
    ----------
    excitation : float or ndarray
        Neural excitation ``u`` (the motor command), clipped to [0, 1].
    activation : float or ndarray
        Current activation ``a``.
    params : PhysiologicalParams

    Returns
    -------
    float or ndarray
        ``(u - a) / tau_act`` while activating (``u > a``), ``(u - a) /
        tau_deact`` while deactivating; continuous in both arguments.
    """
    u = 1.0 - _relu(1.0 - _relu(excitation))
    gap = u - activation
    return _relu(gap) / params.tau_act - _relu(-gap) / params.tau_deact


def passive_energy(length, params):
    """Energy stored in the passive element, J: ``integral of F_max f_P`` from the optimal length.

    ``F_max l_opt ((s / k) (exp(k x / s) - 1) - x) / (exp(k) - 1)`` with ``x
    = max(L - 1, 0)``, ``k = passive_shape`` and ``s = passive_strain``: the
    potential of the passive force, which depends on the length only
    (conservative), so a relaxed muscle's force closes the energy balance.

    Parameters
    ----------
    length : float or ndarray
        Path length in m.
    params : PhysiologicalParams
        The muscle's parameters.

    Returns
    -------
    float or ndarray
        The energy in J, ``>= 0``.
    """
    k, strain = params.passive_shape, params.passive_strain
    x = _relu(normalized_length(length, params) - 1.0)
    integral = (strain / k * np.expm1(k * x / strain) - x) / np.expm1(k)
    return params.f_max * params.optimal_fiber_length * integral
