"""The twitch phase of a recording as the rules see it, with the rest phase's noise bands and eq. 9's scale.

A recording for the learner is its learning stage: a rest (the thesis's
noise collection) up to ``rest_until``, then the twitch phase.
:meth:`ConnectivityLearner.fit <reflexlite.learning.learner.ConnectivityLearner.fit>`
cuts it at ``rest_until`` with :func:`twitch_phase`, refusing what it cannot
learn from, and hands the :class:`TwitchPhase` to its rule.

Refusals. Each catches an input that the equations would accept and turn
into a confident but meaningless matrix:

* a column that is a row index or a clock, not a sensor (``Unnamed: 0`` from
  pandas, ``timestamp_ns``): it rises at the same rate at every sample, so its
  rest-phase noise band has (nearly) zero width and rounding jitter
  afterwards "connects" it to every motor;
* a time axis that is not in seconds (sample numbers, milliseconds): the
  rest phase, given in seconds, then covers the wrong samples;
* a sensor whose noise band has zero width (no noise at rest) but that moves
  afterwards: every change, however tiny, would count as a response;
* values so large that the derivatives overflow.

A sensor that never changes at all is harmless (its column is 0, which is
what the data say) and only warned about.
"""

from __future__ import annotations

import re
import warnings
from dataclasses import dataclass

import numpy as np

from .thesis import binarize_motors, noise_bounds, sensor_derivative

#: Sample periods (s) taken as plausible for a time axis in seconds: 0.1 ms to 1 s
#: (10 kHz down to 1 Hz; the thesis records at 20 Hz).
PLAUSIBLE_PERIOD = (1e-4, 1.0)

#: Relative spread of the rate of change below which a monotonic column is a ramp (a clock).
RAMP_SPREAD = 1e-6

_INDEX_NAME = re.compile(r"^(unnamed: ?\d+|index|level_\d+)$", re.IGNORECASE)
_SHOWN = 3  # channel names listed in one message


class SampleError(ValueError):
    """A bad value at one sample of one channel (the command line turns ``sample`` into a file line).

    Parameters
    ----------
    message : str
        What is wrong.
    sample : int
        The sample's index (0-based) in the recording.
    channel : str
        The channel's name.
    """

    def __init__(self, message, sample, channel):
        super().__init__(message)
        self.sample, self.channel = sample, channel


def _names(names):
    shown = ", ".join(repr(n) for n in names[:_SHOWN])
    return shown + (f" (+{len(names) - _SHOWN} more)" if len(names) > _SHOWN else "")


def time_unit_problem(time):
    """Why ``time`` does not look like seconds (a sentence), or None.

    Parameters
    ----------
    time : ndarray, shape (T,)
        A recording's time axis.

    Returns
    -------
    str or None
        The reason, when the median step is no plausible sample period in
        seconds (:data:`PLAUSIBLE_PERIOD`).
    """
    if time.size < 2:
        return None
    period = float(np.median(np.diff(time)))
    low, high = PLAUSIBLE_PERIOD
    if low <= period < high:
        return None
    integer = bool(np.all(time == np.round(time)))
    what = "sample numbers" if integer and period == 1.0 else (
        "milliseconds or sample numbers" if integer else "a unit other than seconds")
    return (f"time does not look like seconds: its median step is {period:g}, a sample rate of "
            f"{1.0 / period:g} Hz (plausible: {1 / high:g} Hz to {1 / low:g} Hz), "
            f"so it is probably in {what}")


def _ramp(values, time):
    """True if ``values`` change at every sample in one direction at a constant rate (a clock or index)."""
    if values.size < 3:
        return False
    steps = np.diff(values)
    if not (np.all(steps > 0) or np.all(steps < 0)):
        return False
    with np.errstate(all="ignore"):
        rate = steps / np.diff(time)
        spread = (rate.max() - rate.min()) / abs(float(np.median(rate)))
    return bool(spread < RAMP_SPREAD)


def _check_not_index_or_clock(recording):
    """Raise if a sensor column is a row index or a clock (see the module docstring)."""
    for j, name in enumerate(recording.sensor_names):
        values = recording.sensor[:, j]
        ramp = _ramp(values, recording.time)
        if not (ramp or _INDEX_NAME.match(name)):
            continue
        steps = np.abs(np.diff(values))
        if _INDEX_NAME.match(name) or (np.all(values == np.round(values)) and np.all(steps == 1)):
            kind = "a row index" + (" (as pandas writes one)" if name.lower().startswith("unnamed") else "")
        else:
            kind = "a clock or time stamp"
        shown = ", ".join(f"{v:g}" for v in values[:3])
        why = "it rises at the same rate at every sample" if ramp else "its name"
        raise ValueError(
            f"sensor {name!r} looks like {kind}, not a sensor ({why}: {shown}, ...); leave it out "
            f"(learn --sensors, or Recording.select(sensors=[...]))")


def _check_finite_derivative(derivative, recording):
    """Raise :class:`SampleError` at the first sample where a sensor's derivative overflows."""
    bad = ~np.isfinite(derivative)
    if not bad.any():
        return
    k, j = (int(i) for i in np.argwhere(bad)[0])
    name = recording.sensor_names[j]
    before, after = float(recording.sensor[k - 1, j]), float(recording.sensor[k, j])
    raise SampleError(
        f"sensor {name!r} jumps from {before:g} to {after:g} between times {float(recording.time[k - 1]):g} "
        f"and {float(recording.time[k]):g} s: its derivative overflows (values this large are not "
        f"measurements)", k, name)


def _check_motor_drive(recording, n_rest):
    """Raise if a motor's integrated command overflows (eq. 9's denominator)."""
    dt = np.diff(recording.time)[n_rest - 1:]
    drive = (np.abs(recording.motor[n_rest:]) * dt[:, None]).sum(axis=0)
    for i in np.flatnonzero(~np.isfinite(drive)):
        name = recording.motor_names[i]
        k = n_rest + int(np.argmax(np.abs(recording.motor[n_rest:, i])))
        raise SampleError(f"motor {name!r}: its commands (up to {float(recording.motor[k, i]):g}) are too "
                          f"large to integrate", k, name)


def _check_noise_bands(n_min, n_max, d_learn, recording, rest_until):
    """Raise for zero-width bands on moving sensors; warn about sensors that never change."""
    zero = np.flatnonzero(n_min == n_max)
    if zero.size == 0:
        return
    names = recording.sensor_names
    flat = [j for j in zero if np.all(d_learn[:, j] == n_min[j])]
    moving = [j for j in zero if j not in flat]
    if moving:
        band = ", ".join(f"{names[j]!r} at {float(n_min[j]):g}/s" for j in moving[:_SHOWN])
        raise ValueError(
            f"sensor(s) {_names([names[j] for j in moving])} have a zero-width noise band: the derivative is "
            f"the same at every rest-phase sample (time < rest_until = {rest_until!r} s; {band}), so any "
            f"change afterwards, however small, would count as a response; the rest phase must show "
            f"each sensor's noise (or leave the sensor out: learn --sensors, Recording.select)")
    if len(flat) == len(names):
        raise ValueError("no sensor changes in the recording (every sensor is constant, or changes "
                         "at a constant rate): there is nothing to learn from")
    warnings.warn(f"sensor(s) never change: {_names([names[j] for j in flat])}; their columns of "
                  f"C, A and Q are 0", RuntimeWarning, stacklevel=3)


def _check_widened(n_min, n_max, margin, recording):
    """Raise if ``margin`` widened a noise band past the largest float."""
    bad = np.flatnonzero(~(np.isfinite(n_min) & np.isfinite(n_max)))
    if bad.size:
        raise ValueError(f"margin {margin!r} is too large: the widened noise band of sensor "
                         f"{recording.sensor_names[int(bad[0])]!r} is no longer a finite number")


@dataclass(frozen=True, eq=False)
class TwitchPhase:
    """The twitch-phase signals, prepared once by :class:`~reflexlite.learning.learner.ConnectivityLearner`.

    Attributes
    ----------
    time : ndarray, shape (T,)
        Sample times of the twitch phase, s.
    motor : ndarray, shape (T, M)
        Motor commands.
    motor_before : ndarray, shape (M,)
        The command of the last rest-phase sample, so that the first
        learning sample's motor change is defined.
    sensor : ndarray, shape (T, S)
        Sensor values.
    derivative : ndarray, shape (T, S)
        Backward-difference sensor derivatives (the first uses the last rest
        sample).
    sensor_step : ndarray, shape (T, S)
        Per-sample sensor change ``S(t) - S(t - 1)`` (the same boundary).
    dt : ndarray, shape (T,)
        ``time[k] - time[k - 1]``, s.
    noise_min, noise_max : ndarray, shape (S,)
        The noise band of each derivative (after the learner's margin).
    rest_sensor_min, rest_sensor_max : ndarray, shape (S,)
        Smallest and largest sensor values in the rest phase.
    rest_motor_scale : ndarray, shape (M,)
        Largest ``|command|`` in the rest phase.
    scale : ndarray, shape (S,)
        ``max_t |derivative|`` over the twitch phase, 1 for a flat sensor
        (eq. 9's normaliser).
    """

    time: np.ndarray
    motor: np.ndarray
    motor_before: np.ndarray
    sensor: np.ndarray
    derivative: np.ndarray
    sensor_step: np.ndarray
    dt: np.ndarray
    noise_min: np.ndarray
    noise_max: np.ndarray
    rest_sensor_min: np.ndarray
    rest_sensor_max: np.ndarray
    rest_motor_scale: np.ndarray
    scale: np.ndarray

    @property
    def motor_step(self):  # property: numpydoc ignore=RT01
        """Per-sample motor change ``M(t) - M(t - 1)``, shape (T, M)."""
        return np.diff(self.motor, axis=0, prepend=self.motor_before[None, :])


def twitch_phase(recording, rest_until, *, min_rest, uses_lag, max_lag, margin, margin_given):
    """The twitch phase of ``recording`` after ``rest_until``, its noise bands from the rest before.

    Parameters
    ----------
    recording : Recording
        Rest (noise) phase followed by the twitches.
    rest_until : float
        End of the rest phase, on the recording's own time axis.
    min_rest : int
        Fewest rest-phase samples accepted (the learner's ``MIN_REST_SAMPLES``).
    uses_lag : bool
        Whether the rule searches ``max_lag`` samples (then the twitch
        phase must be longer).
    max_lag : int
        The rule's largest lag in samples.
    margin : float
        Factor ``>= 1`` that widens each noise band about its centre.
    margin_given : object
        ``margin`` as the user gave it, for the messages.

    Returns
    -------
    phase : TwitchPhase
        The prepared signals, noise bands (widened) and scale.
    inactive : tuple of str
        Motors never active in the twitch phase.

    Raises
    ------
    ValueError
        As :meth:`ConnectivityLearner.fit <reflexlite.learning.learner.ConnectivityLearner.fit>`
        says, for the recording.

    Warns
    -----
    RuntimeWarning
        As :meth:`ConnectivityLearner.fit <reflexlite.learning.learner.ConnectivityLearner.fit>`
        says; ``stacklevel=3`` points at fit's caller.
    """
    time = recording.time
    start, end = float(time[0]), float(time[-1])
    # time is strictly increasing, so the rest phase is a prefix.
    n_rest = int(np.searchsorted(time, rest_until, side="left"))
    if n_rest < min_rest:
        raise ValueError(
            f"the rest phase has only {n_rest} samples with time < rest_until = {rest_until!r} s "
            f"(the recording starts at {start!r} s; rest_until is on the recording's own time "
            f"axis); at least {min_rest} are needed for the noise bounds"
        )
    n_learn = time.size - n_rest
    if n_learn == 0:
        raise ValueError(
            f"no twitch-phase samples: every sample has time < rest_until = {rest_until!r} s "
            f"(the recording ends at {end!r} s)"
        )
    if uses_lag and max_lag >= n_learn:
        raise ValueError(
            f"max_lag ({max_lag}) must be smaller than the number of twitch-phase samples "
            f"({n_learn}, time >= rest_until = {rest_until!r} s)"
        )

    _check_not_index_or_clock(recording)
    problem = time_unit_problem(time)
    if problem:
        warnings.warn(f"{problem}; rest_until and the rates are read as seconds", RuntimeWarning,
                      stacklevel=3)
    with np.errstate(over="ignore", invalid="ignore"):  # overflow is reported below, by channel
        derivative = sensor_derivative(recording.sensor, time)
    _check_finite_derivative(derivative, recording)
    _check_motor_drive(recording, n_rest)
    n_min, n_max = noise_bounds(derivative[1:n_rest])
    with np.errstate(over="ignore", invalid="ignore"):
        widen = (margin - 1.0) * (n_max - n_min) / 2.0  # 0 for margin 1: the exact thesis bounds
        n_min, n_max = n_min - widen, n_max + widen
    _check_widened(n_min, n_max, margin_given, recording)

    d_learn = derivative[n_rest:]
    _check_noise_bands(n_min, n_max, d_learn, recording, rest_until)
    motor = recording.motor[n_rest:]
    active = binarize_motors(motor).any(axis=0)
    if not active.any():
        raise ValueError(
            f"no motor is active in the twitch phase (time >= rest_until = {rest_until!r} s): "
            f"every motor command is 0 there"
        )
    inactive = tuple(name for name, a in zip(recording.motor_names, active) if not a)
    if inactive:
        warnings.warn(
            f"motor(s) never active in the twitch phase (time >= rest_until = {rest_until!r} s): "
            f"{', '.join(inactive)}; their rows of C, A and Q are 0",
            RuntimeWarning,
            stacklevel=3,
        )

    scale = np.abs(d_learn).max(axis=0)
    scale = np.where(scale > 0, scale, 1.0)  # flat sensor: Q column is 0 anyway
    phase = TwitchPhase(
        time=time[n_rest:],
        motor=motor,
        motor_before=recording.motor[n_rest - 1],
        sensor=recording.sensor[n_rest:],
        derivative=d_learn,
        sensor_step=np.diff(recording.sensor, axis=0)[n_rest - 1 :],
        dt=np.diff(time)[n_rest - 1 :],  # dt[k] = time[k] - time[k - 1], learning rows
        noise_min=n_min,
        noise_max=n_max,
        rest_sensor_min=recording.sensor[:n_rest].min(axis=0),
        rest_sensor_max=recording.sensor[:n_rest].max(axis=0),
        rest_motor_scale=np.abs(recording.motor[:n_rest]).max(axis=0),
        scale=scale,
    )
    return phase, inactive
