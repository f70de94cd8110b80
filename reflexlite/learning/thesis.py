"""The thesis's learning rule: eqs. 6-9, one pure function per equation.

This is the self-organisation stage of the thesis (section 4.2): from the
twitch phase of a recording that starts with a rest (noise) phase, find
which sensors respond to which motor (the adjacency ``A``) and with which sign
and strength (the quantified matrix ``Q``).

1. :func:`sensor_derivative` -- the causal (backward-difference) derivative
   of every sensor;
2. :func:`noise_bounds` -- the band ``[N_min, N_max]`` of each sensor's
   derivative during the rest phase;
3. :func:`binarize_sensors`, :func:`binarize_motors` -- eq. 6;
4. :func:`connectivity` -- eq. 7, the fraction of motor-active samples at
   which the sensor is active ``l`` samples later, maximised over the lag;
5. :func:`adjacency` -- eq. 8, ``C > threshold``;
6. :func:`quantify` -- eq. 9, signed and normalised strength of each
   connection.

:class:`ThesisRule` runs eqs. 6-9 in order on the
:class:`~reflexlite.learning.TwitchPhase` that
:class:`~reflexlite.learning.learner.ConnectivityLearner` prepares (which computes the
derivative and the noise bounds itself, with the functions above). Matrices
are indexed ``[motor, sensor]``: one row per motor, one column per sensor, as
in the thesis's figure 8.
"""

from __future__ import annotations

import numpy as np

from .. import _validate as check
from .rule import Rule, RuleResult

__all__ = [
    "ThesisRule",
    "adjacency",
    "binarize_motors",
    "binarize_sensors",
    "connectivity",
    "noise_bounds",
    "quantify",
    "sensor_derivative",
]

# --------------------------------------------------------------------------
# Validation helpers
# --------------------------------------------------------------------------


def _binary(name, value):
    """``value`` as an int8 0/1 matrix, raising on any other entry."""
    arr = check.finite_array(name, value, ndim=2)
    if not np.all((arr == 0) | (arr == 1)):
        raise ValueError(f"{name} must contain only 0 and 1 (a binarized signal)")
    return arr.astype(np.int8)


def _same_rows(names, arrays):
    rows = {name: arr.shape[0] for name, arr in zip(names, arrays)}
    if len(set(rows.values())) > 1:
        shown = ", ".join(f"{k} has {v}" for k, v in rows.items())
        raise ValueError(f"all signals need the same number of samples: {shown}")


# --------------------------------------------------------------------------
# The equations
# --------------------------------------------------------------------------


def sensor_derivative(sensor, time):
    """Backward-difference derivative of each sensor (causal).

    Parameters
    ----------
    sensor : array_like, shape (T, S) or (T,)
        Sensor samples.
    time : array_like, shape (T,)
        Sample times in seconds, strictly increasing; any spacing, even
        irregular.

    Returns
    -------
    numpy.ndarray, same shape as ``sensor``
        ``(sensor[k] - sensor[k-1]) / (time[k] - time[k-1])`` for ``k >= 1``;
        row 0 is 0 (there is no earlier sample).

    Notes
    -----
    Backward, not central, differences: at sample ``k`` they need only
    samples up to ``k``, so the reflex controller can compute exactly the
    same quantity online. The two must use this one definition, otherwise the
    learned noise bounds and scales would not apply to the controller's
    derivatives.
    """
    sensor = check.finite_array("sensor", sensor, ndim=None)
    time = check.finite_array("time", time, ndim=1)
    if sensor.ndim not in (1, 2):
        raise ValueError(f"sensor must be 1- or 2-dimensional (samples x sensors), got shape {sensor.shape}")
    if sensor.shape[0] != time.size:
        raise ValueError(f"sensor has {sensor.shape[0]} samples but time has {time.size}")
    if time.size == 0:
        raise ValueError("sensor_derivative needs at least one sample, got none")
    dt = np.diff(time)
    if np.any(dt <= 0):
        k = int(np.argmax(dt <= 0))
        raise ValueError(f"time must be strictly increasing (time[{k + 1}] <= time[{k}])")
    out = np.zeros_like(sensor)
    step = dt if sensor.ndim == 1 else dt[:, None]
    out[1:] = np.diff(sensor, axis=0) / step
    return out


def noise_bounds(derivative_rest):
    """Noise band of each sensor's derivative at rest (eq. 6's N_min, N_max).

    Parameters
    ----------
    derivative_rest : array_like, shape (R, S)
        Sensor derivatives over the rest-phase samples, ``R >= 1``.

    Returns
    -------
    n_min, n_max : numpy.ndarray, shape (S,)
        Per-sensor minimum and maximum of the derivative.
    """
    d = check.finite_array("derivative_rest", derivative_rest, ndim=2)
    if d.shape[0] == 0:
        raise ValueError("derivative_rest has no samples; the noise bounds need at least one")
    return d.min(axis=0), d.max(axis=0)


def binarize_sensors(derivative, n_min, n_max):
    """Sensor activity: 0 inside the noise band, 1 outside (eq. 6).

    Parameters
    ----------
    derivative : array_like, shape (T, S)
        Sensor derivatives.
    n_min, n_max : array_like, shape (S,)
        Noise bounds per sensor, ``n_min <= n_max``.

    Returns
    -------
    numpy.ndarray of int8, shape (T, S)
        0 where ``n_min <= derivative <= n_max`` (bounds included), else 1.
    """
    d = check.finite_array("derivative", derivative, ndim=2)
    lo = check.finite_array("n_min", n_min, ndim=1)
    hi = check.finite_array("n_max", n_max, ndim=1)
    for name, bound in (("n_min", lo), ("n_max", hi)):
        if bound.size != d.shape[1]:
            raise ValueError(f"{name} has {bound.size} entries but derivative has {d.shape[1]} sensors")
    if np.any(lo > hi):
        j = int(np.argmax(lo > hi))
        raise ValueError(f"noise bounds are inverted for sensor {j}: n_min = {lo[j]} > n_max = {hi[j]}")
    return ((d < lo) | (d > hi)).astype(np.int8)


def binarize_motors(motor):
    """Motor activity: 0 where the command is exactly 0, else 1 (eq. 6).

    Parameters
    ----------
    motor : array_like, shape (T, M)
        Motor commands.

    Returns
    -------
    numpy.ndarray of int8, shape (T, M)
        1 wherever the command is non-zero; negative commands (e.g. an
        ECCEROBOT motor driven backwards) count as active.
    """
    return (check.finite_array("motor", motor, ndim=2) != 0).astype(np.int8)


def _lagged_counts(s_bin, m_bin, max_lag):
    """``counts[l, i, j]`` = number of t with ``M_i[t] = S_j[t + l] = 1``."""
    n = s_bin.shape[0]
    # float64 matrix products go through BLAS; sums of 0/1 products are
    # exact integers far below 2**53.
    s = s_bin.astype(np.float64)
    m = m_bin.astype(np.float64)
    counts = np.stack([m[: n - lag].T @ s[lag:] for lag in range(max_lag + 1)])
    return np.rint(counts).astype(np.int64)


def connectivity(s_bin, m_bin, max_lag):
    """Lagged motor-to-sensor connectivity (eq. 7).

    Parameters
    ----------
    s_bin : array_like of 0/1, shape (T, S)
        Binarized sensor activity (:func:`binarize_sensors`).
    m_bin : array_like of 0/1, shape (T, M)
        Binarized motor activity (:func:`binarize_motors`).
    max_lag : int
        Largest lag tried, in samples, ``0 <= max_lag < T``.

    Returns
    -------
    C : numpy.ndarray of float, shape (M, S)
        ``C[i, j] = max over l = 0..max_lag of
        sum_t S_j[t + l] M_i[t] / sum_t M_i[t]``, the sum in the numerator
        running over the ``t`` with ``t + l < T``: the fraction of the
        samples at which motor ``i`` is active that are followed, ``l``
        samples later, by activity of sensor ``j``. Always in ``[0, 1]``.
    best_lag : numpy.ndarray of int, shape (M, S)
        The smallest ``l`` attaining that maximum.

    Notes
    -----
    The denominator is the thesis's ``xCorr(M_i, M_i)`` at lag 0, over all
    samples and the same for every lag, so that lags are compared on one
    scale: a motor-active sample fewer than ``l`` samples before the end
    counts as a miss at lag ``l``.

    Ties are broken towards the smaller lag, which is independent of the
    order of motors and sensors. The maximum is taken on integer counts, so
    ties are exact. A motor that is never active gets a row of zeros in both
    outputs.
    """
    s_bin = _binary("s_bin", s_bin)
    m_bin = _binary("m_bin", m_bin)
    _same_rows(("s_bin", "m_bin"), (s_bin, m_bin))
    max_lag = check.integer("max_lag", max_lag, minimum=0)
    n = s_bin.shape[0]
    if max_lag >= n:
        raise ValueError(f"max_lag ({max_lag}) must be smaller than the number of samples ({n})")
    counts = _lagged_counts(s_bin, m_bin, max_lag)
    best_lag = counts.argmax(axis=0)  # argmax returns the first, i.e. smallest, lag
    best = np.take_along_axis(counts, best_lag[None], axis=0)[0]
    n_active = m_bin.sum(axis=0, dtype=np.int64)[:, None]
    C = np.divide(best, n_active, out=np.zeros(best.shape), where=n_active > 0)
    return C, best_lag.astype(np.int64)


def adjacency(C, threshold):
    """Thresholded connectivity (eq. 8).

    Parameters
    ----------
    C : array_like, shape (M, S)
        Connectivity from :func:`connectivity`.
    threshold : float
        The thesis's ``T``.

    Returns
    -------
    numpy.ndarray of int8, shape (M, S)
        1 where ``C > threshold`` (strictly), else 0.
    """
    C = check.finite_array("C", C, ndim=2)
    threshold = check.finite("threshold", threshold)
    return (threshold < C).astype(np.int8)


def quantify(derivative, motor, A, best_lag, dt, scale):
    """Signed, normalised strength of each connection (eq. 9).

    Parameters
    ----------
    derivative : array_like, shape (T, S)
        Sensor derivatives (:func:`sensor_derivative`) over the twitch
        phase.
    motor : array_like, shape (T, M)
        Raw motor commands over the same samples.
    A : array_like of 0/1, shape (M, S)
        Adjacency (:func:`adjacency`); ``Q`` is computed only where it is 1.
    best_lag : array_like of int, shape (M, S)
        Lag of each connection in samples (:func:`connectivity`).
    dt : float or array_like, shape (T,)
        Duration of each sample in seconds, ``dt[k] = time[k] - time[k-1]``
        (``1 / sample_rate`` for regular sampling); positive.
    scale : array_like, shape (S,)
        Positive per-sensor normaliser, the thesis's ``max(dS_j/dt)``;
        :class:`ConnectivityLearner` uses ``max_t |dS_j/dt|`` over the
        twitch phase.

    Returns
    -------
    numpy.ndarray of float, shape (M, S)
        ``Q[i, j] = -(sum_{t: M_i[t] != 0, t + l < T} dS_j[t + l] dt[t + l])
        / ((sum_t |M_i[t]| dt[t]) * scale[j])`` with ``l = best_lag[i, j]``;
        0 where ``A`` is 0 or motor ``i`` is never active.

    Notes
    -----
    *Reconstructed* (the extracted eq. 9 is garbled): both integrals run
    over the samples at which motor ``i`` is active, the sensor's shifted by
    the connection's lag, since over a whole recording of returning twitches
    the sensor integral would cancel. The numerator integrates the derivative
    over the sensor's own samples (``dt[t + l]``), so with backward
    differences it is exactly the sensor's net change during those samples,
    at any sample spacing. The denominator is the integral of the raw
    command magnitude ``|M_i|``.

    The minus sign makes the matrix read as a reflex: a muscle that shortens
    while its motor is active (its length derivative is negative) gets a
    positive, excitatory, connection from its length sensor -- stretching
    the muscle will excite it (the myotatic reflex). A sensor that increases
    during the motor's activity gets a negative, inhibitory, connection.
    """
    d = check.finite_array("derivative", derivative, ndim=2)
    m = check.finite_array("motor", motor, ndim=2)
    _same_rows(("derivative", "motor"), (d, m))
    n, n_sensors = d.shape
    n_motors = m.shape[1]
    A = _binary("A", A)
    lag = check.finite_array("best_lag", best_lag, ndim=2)
    for name, arr in (("A", A), ("best_lag", lag)):
        if arr.shape != (n_motors, n_sensors):
            raise ValueError(
                f"{name} must have shape {(n_motors, n_sensors)} (motors x sensors), got {arr.shape}"
            )
    if np.any(lag < 0) or np.any(lag != np.round(lag)):
        raise ValueError("best_lag must contain non-negative integers")
    lag = lag.astype(np.int64)
    if np.any(lag[A == 1] >= n):
        raise ValueError(f"best_lag must be smaller than the number of samples ({n})")
    dt = check.finite_array("dt", dt, ndim=None)
    if dt.ndim == 0:
        dt = np.full(n, float(dt))  # regular sampling given as one step
    if dt.shape != (n,):
        raise ValueError(f"dt has {dt.size} entries but derivative has {n} samples")
    if np.any(dt <= 0):
        raise ValueError("dt must be positive")
    scale = check.finite_array("scale", scale, ndim=1)
    if scale.size != n_sensors:
        raise ValueError(f"scale has {scale.size} entries but derivative has {n_sensors} sensors")
    if np.any(scale <= 0):
        raise ValueError("scale must be positive for every sensor")

    active = (m != 0).astype(np.float64)
    increment = d * dt[:, None]  # dS_j dt, the sensor change in each sample
    numerator = np.zeros((n_motors, n_sensors))
    for shift in np.unique(lag[A == 1]):  # one matrix product per lag in use
        shifted = active[: n - shift].T @ increment[shift:]
        pick = (A == 1) & (lag == shift)
        numerator[pick] = shifted[pick]
    drive = (np.abs(m) * dt[:, None]).sum(axis=0)[:, None]  # integral of |M_i|
    denominator = drive * scale[None, :]
    Q = np.zeros((n_motors, n_sensors))
    np.divide(-numerator, denominator, out=Q, where=(A == 1) & (drive > 0))
    return Q


# --------------------------------------------------------------------------
# The rule
# --------------------------------------------------------------------------


class ThesisRule(Rule):
    """The thesis's rule: eqs. 6-9 (:func:`binarize_sensors` to :func:`quantify`).

    No parameters of its own: the learner's ``threshold`` is eq. 8's ``T``
    (default 0.05) and its ``max_lag`` eq. 7's ``maxLag`` (default 5).

    Notes
    -----
    Fragile where a sensor leaves its noise band for more samples after a
    twitch ends than after it starts (a deactivation tail): the lag that
    maximises eq. 7 moves eq. 9's window onto the twitch's end, where the
    net change has the opposite sign (SPEC, "Readings revisited"; the MuJoCo
    muscle hip's force sensors with the sensors read after each step are a
    counterexample, ``tests/data/``).
    """

    name = "thesis"
    default_threshold = 0.05
    default_max_lag = 5

    def learn(self, phase, threshold, max_lag):
        """Eqs. 6-9 on a :class:`~reflexlite.learning.TwitchPhase`.

        Parameters
        ----------
        phase : TwitchPhase
            The learning stage's derivatives, motors and noise bands.
        threshold : float
            Eq. 8's ``T``, a cut on ``C``.
        max_lag : int
            Eq. 7's ``maxLag`` in samples.

        Returns
        -------
        RuleResult
            The rule's ``C``, ``A``, ``Q`` and best lags.
        """
        s_bin = binarize_sensors(phase.derivative, phase.noise_min, phase.noise_max)
        C, best_lag = connectivity(s_bin, binarize_motors(phase.motor), max_lag)
        A = adjacency(C, threshold)
        Q = quantify(phase.derivative, phase.motor, A, best_lag, phase.dt, phase.scale)
        return RuleResult(C=C, A=A, Q=Q, best_lag=best_lag)

