"""The differential Hebbian rule: motor change times sensor change, summed over lags.

The rule reads::

    Q_ij = - sum_{l=0..L} sum_t dM_i(t) dS_j(t + l) / (sum_t |dM_i(t)| * max_t |dS_j(t)|)

with ``d`` the per-sample difference over the twitch phase and ``L`` the
learner's ``max_lag``. A twitch's onset (``dM > 0``) and its end (``dM < 0``)
are followed by sensor changes of opposite signs, so both edges add to ``Q``
with the same sign: the rule does not depend on which edge a sensor's
response is longer after. The thesis's rule (eqs. 6-9) counts out-of-band
samples in one lagged window and flips the sign of ``Q`` when a sensor's
response is longer after the twitch's end than after its start (see the
thesis's remark that its rule is close to differential Hebbian learning, and
SPEC "Readings revisited").

The sum over lags telescopes: ``sum_l dS_j(t + l) = S_j(t + L) - S_j(t - 1)``,
so each motor step is multiplied by the sensor's net change over the
``L + 1`` samples from the step on. ``L`` should cover a response's rise
(and any sensor delay) but not reach into the slow swing after a twitch:
about the twitch's duration.

Choices, by measurement (Experiment 1 Hill and 3 ECCEROBOT, seeds 0-9 (0-4 for
``L``); the MuJoCo muscle hip of ``benchmarks/mujoco_muscle_hip.py`` with the sensors
read before and after each step, seeds 0-1; sensor delays of 0-3 samples
made by shifting the sensor columns; all at 20 Hz):

- ``L = 10`` samples (0.5 s, the twitch): no sign error at any delay on any
  body with ``L = 8`` or ``10``; ``L = 5`` flips 8 of the 12 Hill connections at
  a 3-sample delay (the end step's window then still sees the twitch's own
  shortening), ``L = 20`` and ``40`` flip 8 at delays 0-2 (the leg's 1 Hz
  swing).
- An *absolute* cut on ``|Q|``, default 0.2. Over all those fits the
  weakest expected connection has ``|Q| = 0.363`` and the strongest
  unconnected pair ``0.042``. Relative to each motor's largest ``|Q|`` the
  same fits give 0.104 and 0.009: a similar gap, but a relative cut keeps
  the strongest entries of a motor that moves nothing (noise). Neither
  survives every sample rate with one value: ``|Q|`` of a smooth sensor
  grows with the rate (``max |dS|`` per sample shrinks), of a stepping one
  (a Hill force) it does not. With ``L = 0.5 s`` in samples and the full
  protocol (30 twitches, seeds 0-2), the cut 0.2 separates every body at
  20-100 Hz (weakest expected 0.52, strongest unconnected 0.17 at 100 Hz);
  at 200 Hz the Hill legs' residual swing reaches 0.35, and with 12
  twitches it passes 0.2 from 50 Hz on in some seeds (``tests/test_learning_invariance.py``).
"""

from __future__ import annotations

import numpy as np

from .. import _validate as check
from .rule import Rule, RuleResult, non_negative_threshold, thresholded


def differential_hebbian(motor_step, sensor_step, max_lag):
    """Unthresholded differential Hebbian strengths and the lag contributing most.

    Parameters
    ----------
    motor_step : array_like, shape (T, M)
        Per-sample motor changes ``M(t) - M(t - 1)``.
    sensor_step : array_like, shape (T, S)
        Per-sample sensor changes ``S(t) - S(t - 1)``.
    max_lag : int
        ``L``, the largest lag in samples, ``0 <= L < T``.

    Returns
    -------
    Q : ndarray, shape (M, S)
        The formula of the module docstring for every pair; 0 for a motor
        that never changes or a sensor that never changes.
    best_lag : ndarray of int, shape (M, S)
        The ``l`` whose term ``sum_t dM_i(t) dS_j(t + l)`` is largest in
        magnitude (the smallest such ``l`` on ties).
    """
    dm = check.finite_array("motor_step", motor_step, ndim=2)
    ds = check.finite_array("sensor_step", sensor_step, ndim=2)
    if dm.shape[0] != ds.shape[0]:
        raise ValueError(f"motor_step has {dm.shape[0]} samples but sensor_step has {ds.shape[0]}")
    n = dm.shape[0]
    max_lag = check.integer("max_lag", max_lag, minimum=0)
    if max_lag >= n:
        raise ValueError(f"max_lag ({max_lag}) must be smaller than the number of samples ({n})")
    terms = np.stack([dm[: n - lag].T @ ds[lag:] for lag in range(max_lag + 1)])
    drive = np.abs(dm).sum(axis=0)[:, None]
    span = np.abs(ds).max(axis=0)[None, :]
    denominator = drive * span
    Q = np.zeros(terms.shape[1:])
    np.divide(-terms.sum(axis=0), denominator, out=Q, where=denominator > 0)
    return Q, np.abs(terms).argmax(axis=0).astype(np.int64)


class DifferentialRule(Rule):
    """Differential Hebbian learning (module docstring); no parameters of its own.

    The learner's ``threshold`` is the cut on ``|Q|`` (default 0.2, any
    value >= 0) and its ``max_lag`` the ``L`` of the sum (default 10).
    Attributes it sets on the learner: ``C_ = |Q|`` unthresholded (what is
    cut), ``Q_`` the thresholded ``Q``, ``best_lag_`` the lag contributing
    most.
    """

    name = "differential"
    default_threshold = 0.2
    default_max_lag = 10

    check_threshold = staticmethod(non_negative_threshold)

    def learn(self, phase, threshold, max_lag):
        """Apply the rule to a :class:`~reflexlite.learning.TwitchPhase`.

        Parameters
        ----------
        phase : TwitchPhase
            The learning stage's derivatives, motors and noise bands.
        threshold : float
            The cut on ``|Q|``.
        max_lag : int
            Largest lag in samples searched.

        Returns
        -------
        RuleResult
            The rule's ``C``, ``A``, ``Q`` and best lags.
        """
        raw, best_lag = differential_hebbian(phase.motor_step, phase.sensor_step, max_lag)
        strength = np.abs(raw)
        A, Q = thresholded(raw, strength, threshold)
        return RuleResult(C=strength, A=A, Q=Q, best_lag=best_lag)
