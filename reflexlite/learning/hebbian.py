"""An online Hebbian rule, in the spirit of Enander et al. (J Neurophysiol 2022).

Enander, Jones, Kirkland, Hurless, Jörntell and Loeb ("A model for
self-organization of sensorimotor function: the spinal monosynaptic loop")
start a spinal network from random synaptic gains and let a Hebbian rule
shape them while the body makes spontaneous twitches. Here the network is
the motor-by-sensor weight matrix ``W`` itself, updated sample by sample:

- *presynaptic activity*: each sensor's derivative over the range the
  sensor has covered so far, ``x_j(t) = (dS_j/dt)(t) / r_j(t)`` with
  ``r_j(t) = max S_j - min S_j`` over the samples up to ``t`` (from the rest
  phase on): in ranges per second, whatever the sensor's units;
- *postsynaptic activity*: each motor's command over its largest magnitude
  so far, ``y_i(t) = M_i(t) / m_i(t)`` in [-1, 1];
- *update* (Oja's form, the decay gated by the postsynaptic activity, i.e.
  Grossberg's outstar)::

      W_i <- W_i + (dt / tau) * y_i * (x - y_i * W_i)

  The Hebbian term ``y_i x`` grows a weight when motor and sensor are active
  together; the decay ``- y_i^2 W_i`` is the normalisation: it keeps each
  weight within the range of ``x`` it has seen and acts only while the
  motor is active, so a weight forgets its random start as the motor
  twitches and keeps what it learned while the motor rests. A weight's
  fixed point is ``E[y_i x_j] / E[y_i^2]``: the average rate at which the
  sensor moves through its range while the motor is active. ``tau`` is a
  time constant in seconds of full motor activity, so that the learning does
  not depend on the sample rate.

Why the sensor's range and not its largest derivative: a force that steps
up within one sample (a Hill muscle, or MuJoCo's at 20 Hz) has a largest
derivative proportional to the sample rate, while its average rate of change
during a twitch is not; normalised by the largest derivative its weight
would fall as ``1 / rate`` (measured: the Hill force connections drop below
any useful cut at 100 Hz), normalised by the range it does not (weakest
expected ``|W|`` 0.69-0.85 at 20-200 Hz on the Hill hip, 0.10-0.11 on
ECCEROBOT, 0.77 on the MuJoCo hip).

Weights start small and random: ``W = init_scale * N(0, 1)``, drawn from a
:class:`numpy.random.Generator` seeded with ``seed``. The motor command and
the sensor derivative of the *same* sample meet (no lag search): whatever a
sensor does while a motor is active is credited to the motor, and nothing
after the motor stops, so the tail of a response after a twitch does not
flip its sign.

The learned ``Q = -W / m_i`` (per unit of command, the sign convention of
eq. 9: a sensor that falls while its motor is active excites it; the
magnitude is in sensor ranges per second, not eq. 9's units). A connection
is kept where ``|W_ij| > threshold``, default 0.04 (per second): on
Experiment 1 (Hill, seeds 0-4) and 3 (ECCEROBOT, seeds 0-4) at 20 Hz, seeds
0-2 at 50-200 Hz, and the MuJoCo muscle hip (both sampling conventions,
seeds 0-1, 20-200 Hz), the weakest expected connection has ``|W| = 0.10``
(an ECCEROBOT antagonist force) and the strongest unconnected pair 0.015,
with ``tau = 1 s`` and ``init_scale = 0.01``; 0.04 is about their geometric
mean. The rule also records ``Q`` every ``record_every`` seconds: the
learning curve (see :func:`reflexlite.expected.scores.learning_curve`).
"""

from __future__ import annotations

import numpy as np

from .. import _validate as check
from .rule import Rule, RuleResult, non_negative_threshold, thresholded


def running_max(magnitude, start):
    """``max(start, magnitude[0], ..., magnitude[t])`` for every ``t`` (columnwise).

    Parameters
    ----------
    magnitude : ndarray, shape (T, N)
        The values (their absolute values are taken).
    start : array_like, shape (N,)
        The maximum before the first sample.

    Returns
    -------
    ndarray, shape (T, N)
        The running maximum of ``|magnitude|``, never below ``start``.
    """
    out = np.maximum.accumulate(np.abs(magnitude), axis=0)
    return np.maximum(out, np.asarray(start, dtype=float)[None, :])


def hebbian_weights(motor, sensor, derivative, dt, *, tau, initial, motor_start=None, sensor_start=None,
                    record_at=()):
    """Run the online rule over a twitch phase.

    Parameters
    ----------
    motor : array_like, shape (T, M)
        Motor commands.
    sensor : array_like, shape (T, S)
        Sensor values (for their running range).
    derivative : array_like, shape (T, S)
        Sensor derivatives.
    dt : array_like, shape (T,)
        Sample durations in s.
    tau : float
        Learning time constant, s of full activity.
    initial : array_like, shape (M, S)
        The weights before the first sample.
    motor_start : array_like, shape (M,), optional
        The largest ``|M|`` before the first sample (the rest phase's); 0 if omitted.
    sensor_start : (array_like, array_like), optional
        Smallest and largest sensor values before the first sample (the
        rest phase's); the first sample's if omitted.
    record_at : sequence of int, optional
        Sample indices, increasing, after which to record the weights.

    Returns
    -------
    W : ndarray, shape (M, S)
        The weights after the last sample.
    changed : ndarray of int
        The samples at which ``W`` changed (those with a motor active).
    recorded : ndarray, shape (len(record_at), M, S)
        The weights after each sample of ``record_at``.
    motor_scale : ndarray, shape (T, M)
        The running motor normaliser ``m_i(t)``.
    """
    m = check.finite_array("motor", motor, ndim=2)
    s = check.finite_array("sensor", sensor, ndim=2)
    d = check.finite_array("derivative", derivative, ndim=2)
    dt = check.finite_array("dt", dt, ndim=1)
    W = np.array(check.finite_array("initial", initial, ndim=2), dtype=float)
    if not (m.shape[0] == s.shape[0] == d.shape[0] == dt.size) or s.shape != d.shape:
        raise ValueError(f"motor {m.shape}, sensor {s.shape}, derivative {d.shape} and dt {dt.shape} "
                         f"must have one row per sample (and sensor and derivative the same shape)")
    if W.shape != (m.shape[1], s.shape[1]):
        raise ValueError(f"initial must have shape {(m.shape[1], s.shape[1])} (motors x sensors), "
                         f"got {W.shape}")
    n_motors, n_sensors = W.shape
    motor_start = np.zeros(n_motors) if motor_start is None else motor_start
    low, high = (s[0], s[0]) if sensor_start is None else sensor_start
    m_scale = running_max(m, motor_start)
    span = (np.maximum(np.maximum.accumulate(s, axis=0), np.asarray(high, dtype=float)[None, :])
            - np.minimum(np.minimum.accumulate(s, axis=0), np.asarray(low, dtype=float)[None, :]))
    y = np.divide(m, m_scale, out=np.zeros_like(m), where=m_scale > 0)
    x = np.divide(d, span, out=np.zeros_like(d), where=span > 0)
    rate = dt / tau
    changed = np.flatnonzero(np.any(y != 0, axis=1))
    record_at = np.asarray(record_at, dtype=np.int64)
    recorded = np.empty((record_at.size, n_motors, n_sensors))
    k = 0
    for t in changed:  # only samples with some motor active change W
        while k < record_at.size and record_at[k] < t:
            recorded[k] = W
            k += 1
        yt = y[t][:, None]
        W += rate[t] * yt * (x[t][None, :] - yt * W)
    recorded[k:] = W
    return W, changed, recorded, m_scale


class HebbianRule(Rule):
    """Online Hebbian learning (module docstring).

    Parameters
    ----------
    tau : float, default 1.0
        Learning time constant in seconds of full motor activity (> 0).
    init_scale : float, default 0.01
        Standard deviation of the random initial weights (>= 0), in the
        units of ``W`` (sensor ranges per second).
    seed : int, default 0
        Seed of the initial weights.
    record_every : float, default 1.0
        Spacing in s of the recorded weights (the learning curve), > 0.

    Notes
    -----
    Attributes it sets on the learner: ``C_ = |W|`` (what is thresholded),
    ``Q_`` the thresholded ``-W / m``, ``best_lag_`` zeros (no lag), and
    ``history_time_`` (K,) with ``history_Q_`` (K, M, S): the learner's ``Q``
    (unthresholded) at those times, the first after the twitch phase's
    first sample (the random initial weights, unless a motor is active
    there) and the last at its end; ``weights_`` the final ``W``.
    """

    name = "hebbian"
    default_threshold = 0.04
    default_max_lag = None
    uses_lag = False

    check_threshold = staticmethod(non_negative_threshold)

    def __init__(self, tau=1.0, init_scale=0.01, seed=0, record_every=1.0):
        self.tau = tau
        self.init_scale = init_scale
        self.seed = seed
        self.record_every = record_every

    def learn(self, phase, threshold, max_lag):
        """Apply the rule to a :class:`~reflexlite.learning.TwitchPhase` (``max_lag`` is unused).

        Parameters
        ----------
        phase : TwitchPhase
            The learning stage's derivatives, motors and noise bands.
        threshold : float
            The cut on ``|W|``.
        max_lag : int
            Unused (the rule has no lag search).

        Returns
        -------
        RuleResult
            The rule's ``C`` (``|W|``), ``A``, ``Q``, zero lags, and the learning
            curve's history in ``extra``.

        Raises
        ------
        ValueError
            If ``tau``, ``init_scale``, ``seed`` or ``record_every`` is invalid.
        """
        tau = check.positive("tau", self.tau)
        init_scale = check.non_negative("init_scale", self.init_scale)
        seed = check.integer("seed", self.seed, minimum=0)
        every = check.positive("record_every", self.record_every)
        n_motors, n_sensors = phase.motor.shape[1], phase.derivative.shape[1]
        rng = np.random.default_rng(seed)
        initial = init_scale * rng.standard_normal((n_motors, n_sensors))
        # The learning curve: the weights every `every` seconds (after the last sample at or
        # before each time).
        time = phase.time
        grid = np.append(np.arange(time[0], time[-1], every), time[-1])
        at = np.searchsorted(time, grid, side="right") - 1
        W, _, recorded, m_scale = hebbian_weights(
            phase.motor, phase.sensor, phase.derivative, phase.dt, tau=tau, initial=initial,
            motor_start=phase.rest_motor_scale, sensor_start=(phase.rest_sensor_min, phase.rest_sensor_max),
            record_at=at)

        final_scale = m_scale[-1]
        per_command = np.divide(1.0, final_scale, out=np.zeros_like(final_scale), where=final_scale > 0)
        raw = -W * per_command[:, None]
        A, Q = thresholded(raw, np.abs(W), threshold)

        scale_then = m_scale[at]
        inv = np.divide(1.0, scale_then, out=np.zeros_like(scale_then), where=scale_then > 0)
        history = -recorded * inv[:, :, None]
        extra = {"history_time_": grid, "history_Q_": history, "weights_": W}
        return RuleResult(C=np.abs(W), A=A, Q=Q, best_lag=np.zeros(W.shape, dtype=np.int64), extra=extra)
