"""Learning motor-to-sensor connectivity from single muscle twitches.

This is the self-organisation stage of the thesis (section 4.2, eqs. 6-9):
from a recording that starts with a rest (noise) phase and continues with
single muscle twitches, find which sensors respond to which motor (the
adjacency ``A``) and with which sign and strength (the quantified matrix
``Q``).

One pure function per equation, and :class:`ConnectivityLearner`, a
scikit-learn style estimator that runs them in order on a
:class:`~reflexlite.recording.Recording`:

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

Matrices are indexed ``[motor, sensor]``: one row per motor, one column per
sensor, as in the thesis's figure 8.
"""

from __future__ import annotations

import numbers
import warnings

import numpy as np

from . import _validate as check
from .recording import Recording

# Every bad input raises ValueError, even a wrong type (see recording.py).
# ruff: noqa: TRY004

__all__ = [
    "MIN_REST_SAMPLES",
    "ConnectivityLearner",
    "NotFittedError",
    "adjacency",
    "binarize_motors",
    "binarize_sensors",
    "connectivity",
    "noise_bounds",
    "quantify",
    "sensor_derivative",
]

#: Fewest rest-phase samples :meth:`ConnectivityLearner.fit` accepts; fewer
#: give noise bounds too narrow to mean anything.
MIN_REST_SAMPLES = 10

_TABLE_KINDS = ("A", "C", "Q")


class NotFittedError(RuntimeError):
    """Raised when a :class:`ConnectivityLearner` is used before :meth:`~ConnectivityLearner.fit`."""


# --------------------------------------------------------------------------
# Validation helpers
# --------------------------------------------------------------------------


def _matrix(name, value, ndim=2):
    return check.finite_array(name, value, ndim=ndim)


def _binary(name, value):
    """``value`` as an int8 0/1 matrix, raising on any other entry."""
    arr = _matrix(name, value)
    if not np.all((arr == 0) | (arr == 1)):
        raise ValueError(f"{name} must contain only 0 and 1 (a binarized signal)")
    return arr.astype(np.int8)


def _lag(name, value):
    """A non-negative int; bool and float are rejected (``True`` is not a lag)."""
    if isinstance(value, bool) or not isinstance(value, numbers.Integral):
        raise ValueError(f"{name} must be a non-negative integer (samples), got {value!r}")
    if value < 0:
        raise ValueError(f"{name} must be a non-negative integer (samples), got {value!r}")
    return int(value)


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
    sensor = _matrix("sensor", sensor, ndim=None)
    time = _matrix("time", time, ndim=1)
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
    d = _matrix("derivative_rest", derivative_rest)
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
    d = _matrix("derivative", derivative)
    lo = _matrix("n_min", n_min, ndim=1)
    hi = _matrix("n_max", n_max, ndim=1)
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
    return (_matrix("motor", motor) != 0).astype(np.int8)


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
    max_lag = _lag("max_lag", max_lag)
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
    C = _matrix("C", C)
    threshold = check.finite("threshold", threshold)
    return (threshold < C).astype(np.int8)


def quantify(derivative, motor, A, best_lag, dt, scale):
    """Signed, normalised strength of each connection (eq. 9).

    Parameters
    ----------
    derivative : array_like, shape (T, S)
        Sensor derivatives (:func:`sensor_derivative`) over the learning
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
        learning phase.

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
    d = _matrix("derivative", derivative)
    m = _matrix("motor", motor)
    _same_rows(("derivative", "motor"), (d, m))
    n, n_sensors = d.shape
    n_motors = m.shape[1]
    A = _binary("A", A)
    lag = _matrix("best_lag", best_lag)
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
    dt = _matrix("dt", dt, ndim=None)
    if dt.ndim == 0:
        dt = np.full(n, float(dt))  # regular sampling given as one step
    if dt.shape != (n,):
        raise ValueError(f"dt has {dt.size} entries but derivative has {n} samples")
    if np.any(dt <= 0):
        raise ValueError("dt must be positive")
    scale = _matrix("scale", scale, ndim=1)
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
# The estimator
# --------------------------------------------------------------------------


class ConnectivityLearner:
    """Learn adjacency ``A`` and quantified connectivity ``Q`` from a recording.

    Parameters
    ----------
    threshold : float, default 0.05
        Connectivity threshold ``T`` of eq. 8, in ``[0, 1)``: a motor and a
        sensor are connected where ``C > threshold``. The thesis gives no
        value. The weakest true connection in its experiments is a Hill
        force sensor: the force follows the activation at once, so it leaves
        its noise band at a twitch's first sample and then, for a weak
        force-velocity damping, moves within the band: C is then 1/10 for a
        10-sample twitch (0.2 with the default damping). Unconnected pairs
        stay at C <= 0.02 once the legs settle between twitches; 0.05 lies
        between the two.
    max_lag : int, default 5
        Largest lag in samples (not seconds) searched in eq. 7; at 20 Hz the
        default is 0.25 s.
    margin : float, default 1.0
        Factor ``>= 1`` that widens each noise band about its centre:
        ``[c - margin h, c + margin h]`` with ``c`` and ``h`` the centre and
        half-width of ``[N_min, N_max]``. ``margin = 1`` is the thesis; a
        larger margin guards against noise the rest phase did not show.

    Attributes
    ----------
    C_ : numpy.ndarray, shape (M, S)
        Connectivity, eq. 7.
    A_ : numpy.ndarray of int8, shape (M, S)
        Adjacency, eq. 8.
    Q_ : numpy.ndarray, shape (M, S)
        Quantified connectivity, eq. 9; positive = excitatory.
    best_lag_ : numpy.ndarray of int, shape (M, S)
        Lag (samples) at which each ``C_`` entry was attained.
    noise_min_, noise_max_ : numpy.ndarray, shape (S,)
        The noise band actually used (after ``margin``), in sensor units/s.
    derivative_scale_ : numpy.ndarray, shape (S,)
        ``max |dS_j/dt|`` over the learning phase, the normaliser of eq. 9
        (and of the reflex's eq. 10); 1.0 for a sensor that never changes
        there, whose ``Q_`` column is 0 anyway.
    motor_names_, sensor_names_ : tuple of str
        Row and column labels.
    rest_until_ : float
        The ``rest_until`` used.
    sample_rate_ : float
        The recording's sample rate (Hz, from the median step).
    inactive_motors_ : tuple of str
        Motors never active in the learning phase (their rows are 0).

    Notes
    -----
    The derivative is :func:`sensor_derivative` (backward differences). The
    rest-phase noise bounds skip sample 0, whose derivative is 0 by
    definition rather than measured. The first learning sample's derivative
    uses the last rest sample.

    Examples
    --------
    >>> learner = ConnectivityLearner(threshold=0.05).fit(recording)  # doctest: +SKIP
    >>> print(learner.table("Q"))  # doctest: +SKIP
    """

    def __init__(self, threshold=0.05, max_lag=5, margin=1.0):
        self.threshold = threshold
        self.max_lag = max_lag
        self.margin = margin

    def get_params(self, deep=True):
        """Constructor parameters as a dict (scikit-learn convention)."""
        return {"threshold": self.threshold, "max_lag": self.max_lag, "margin": self.margin}

    def __repr__(self):
        args = ", ".join(f"{k}={v!r}" for k, v in self.get_params().items())
        return f"{type(self).__name__}({args})"

    def _checked_params(self):
        # Numbers only: check.finite would also accept the string "0.5" or True.
        for name in ("threshold", "margin"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, numbers.Real):
                raise ValueError(f"{name} must be a real number, got {value!r}")
        threshold = check.in_range("threshold", self.threshold, 0.0, 1.0, high_open=True)
        max_lag = _lag("max_lag", self.max_lag)
        margin = check.finite("margin", self.margin)
        if margin < 1.0:
            raise ValueError(f"margin must be >= 1 (1 = the thesis's noise band), got {self.margin!r}")
        return threshold, max_lag, margin

    def fit(self, recording, rest_until=20.0):
        """Learn ``C_``, ``A_``, ``Q_`` and the noise bounds from ``recording``.

        Parameters
        ----------
        recording : Recording
            Rest (noise) phase followed by the twitches. Motor activity in the
            rest phase (the thesis's tiny noise contractions) is fine.
        rest_until : float, default 20.0
            End of the rest phase, in the recording's own time axis (absolute
            seconds, *not* measured from its first sample). Samples with
            ``time < rest_until`` are used only for the noise bounds; the
            others (the learning phase) for everything else.

        Returns
        -------
        ConnectivityLearner
            ``self``.

        Raises
        ------
        ValueError
            If a parameter is invalid, ``recording`` is not a
            :class:`Recording`, the rest phase has fewer than
            :data:`MIN_REST_SAMPLES` samples, the learning phase is empty or
            not longer than ``max_lag`` samples, or no motor is active in it.

        Warns
        -----
        RuntimeWarning
            If some motors are never active in the learning phase; they get
            zero rows.
        """
        threshold, max_lag, margin = self._checked_params()
        if not isinstance(recording, Recording):
            raise ValueError(f"recording must be a reflexlite Recording, got {type(recording).__name__}")
        rest_until = check.finite("rest_until", rest_until)

        time = recording.time
        start, end = float(time[0]), float(time[-1])
        # time is strictly increasing, so the rest phase is a prefix.
        n_rest = int(np.searchsorted(time, rest_until, side="left"))
        if n_rest < MIN_REST_SAMPLES:
            raise ValueError(
                f"the rest phase has only {n_rest} samples with time < rest_until = {rest_until!r} s "
                f"(the recording starts at {start!r} s; rest_until is on the recording's own time "
                f"axis); at least {MIN_REST_SAMPLES} are needed for the noise bounds"
            )
        n_learn = time.size - n_rest
        if n_learn == 0:
            raise ValueError(
                f"no learning-phase samples: every sample has time < rest_until = {rest_until!r} s "
                f"(the recording ends at {end!r} s)"
            )
        if max_lag >= n_learn:
            raise ValueError(
                f"max_lag ({max_lag}) must be smaller than the number of learning-phase samples "
                f"({n_learn}, time >= rest_until = {rest_until!r} s)"
            )

        derivative = sensor_derivative(recording.sensor, time)
        n_min, n_max = noise_bounds(derivative[1:n_rest])
        widen = (margin - 1.0) * (n_max - n_min) / 2.0  # 0 for margin 1: the exact thesis bounds
        n_min, n_max = n_min - widen, n_max + widen

        d_learn = derivative[n_rest:]
        motor = recording.motor[n_rest:]
        m_bin = binarize_motors(motor)
        active = m_bin.any(axis=0)
        if not active.any():
            raise ValueError(
                f"no motor is active in the learning phase (time >= rest_until = {rest_until!r} s): "
                f"every motor command is 0 there"
            )
        inactive = tuple(name for name, a in zip(recording.motor_names, active) if not a)
        if inactive:
            warnings.warn(
                f"motor(s) never active in the learning phase (time >= rest_until = {rest_until!r} s): "
                f"{', '.join(inactive)}; their rows of C, A and Q are 0",
                RuntimeWarning,
                stacklevel=2,
            )

        s_bin = binarize_sensors(d_learn, n_min, n_max)
        C, best_lag = connectivity(s_bin, m_bin, max_lag)
        A = adjacency(C, threshold)
        scale = np.abs(d_learn).max(axis=0)
        scale = np.where(scale > 0, scale, 1.0)  # flat sensor: Q column is 0 anyway
        dt = np.diff(time)[n_rest - 1 :]  # dt[k] = time[k] - time[k - 1], learning rows
        Q = quantify(d_learn, motor, A, best_lag, dt, scale)

        self.C_, self.A_, self.Q_, self.best_lag_ = C, A, Q, best_lag
        self.noise_min_, self.noise_max_ = n_min, n_max
        self.derivative_scale_ = scale
        self.motor_names_ = tuple(recording.motor_names)
        self.sensor_names_ = tuple(recording.sensor_names)
        self.rest_until_ = rest_until
        self.sample_rate_ = recording.sample_rate
        self.inactive_motors_ = inactive
        # to_dict reports the parameters this fit used, even if changed since.
        self._fitted_params = (threshold, max_lag, margin)
        return self

    # ------------------------------------------------------------------
    # Results
    # ------------------------------------------------------------------

    def _check_fitted(self):
        if not hasattr(self, "Q_"):
            raise NotFittedError(f"{type(self).__name__} is not fitted; call fit(recording) first")

    def sign_matrix(self):
        """Signs of ``Q_``: +1 excitatory, -1 inhibitory, 0 no connection.

        Returns
        -------
        numpy.ndarray of int, shape (M, S)
        """
        self._check_fitted()
        return np.sign(self.Q_).astype(np.int64)

    def to_dict(self):
        """The learned model as a JSON-ready dict.

        Returns
        -------
        dict
            ``motors``, ``sensors`` (names); ``C``, ``A``, ``Q``,
            ``best_lag`` (lists of rows: one per motor, one column per
            sensor); ``noise_bounds`` (``{"min": [...], "max": [...]}`` in
            sensor order); ``derivative_scale`` (per sensor); the parameters
            ``threshold``, ``max_lag``, ``margin``, ``rest_until``; and
            ``sample_rate`` and ``inactive_motors``. Only plain Python
            floats, ints, strs and lists.
        """
        self._check_fitted()
        threshold, max_lag, margin = self._fitted_params
        return {
            "motors": list(self.motor_names_),
            "sensors": list(self.sensor_names_),
            "C": self.C_.tolist(),
            "A": self.A_.astype(int).tolist(),
            "Q": self.Q_.tolist(),
            "best_lag": self.best_lag_.astype(int).tolist(),
            "noise_bounds": {"min": self.noise_min_.tolist(), "max": self.noise_max_.tolist()},
            "derivative_scale": self.derivative_scale_.tolist(),
            "threshold": threshold,
            "max_lag": max_lag,
            "margin": margin,
            "rest_until": float(self.rest_until_),
            "sample_rate": float(self.sample_rate_),
            "inactive_motors": list(self.inactive_motors_),
        }

    def table(self, kind="Q"):
        """A labelled text matrix for printing: rows motors, columns sensors.

        Parameters
        ----------
        kind : {"Q", "A", "C"}
            Which matrix.

        Returns
        -------
        str
            A title line, a header of sensor names and one line per motor;
            fixed-width columns (``A`` as integers, ``C`` and ``Q`` with
            three decimals).
        """
        self._check_fitted()
        check.choice("kind", kind, _TABLE_KINDS)
        matrix = {"A": self.A_, "C": self.C_, "Q": self.Q_}[kind]
        cells = [[f"{int(x)}" if kind == "A" else f"{x:.3f}" for x in row] for row in matrix]
        width = max([len(n) for n in self.sensor_names_] + [len(c) for row in cells for c in row])
        label = max(len(n) for n in self.motor_names_)
        title = {"A": "adjacency A", "C": "connectivity C", "Q": "quantified connectivity Q"}[kind]
        lines = [f"{title} (rows: motors, columns: sensors)"]
        lines.append(" " * label + "".join(f"  {n:>{width}}" for n in self.sensor_names_))
        for name, row in zip(self.motor_names_, cells):
            lines.append(f"{name:<{label}}" + "".join(f"  {c:>{width}}" for c in row))
        return "\n".join(lines)
