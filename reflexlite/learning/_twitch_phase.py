"""The learning phase of a recording as the rules see it: the rest phase's noise bands, eq. 9's scale.

:meth:`ConnectivityLearner.fit <reflexlite.learning.learner.ConnectivityLearner.fit>`
cuts its recording at ``rest_until`` here, refusing (with
:mod:`reflexlite.learning._checks`) what it cannot learn from, and hands the
:class:`~reflexlite.learning.LearningPhase` to its rule.
"""

from __future__ import annotations

import warnings

import numpy as np

from . import LearningPhase
from . import _checks as _fit_checks
from .thesis import binarize_motors, noise_bounds, sensor_derivative


def learning_phase(recording, rest_until, *, min_rest, uses_lag, max_lag, margin, margin_given):
    """The learning phase of ``recording`` after ``rest_until``, its noise bands from the rest before.

    Parameters
    ----------
    recording : Recording
        Rest (noise) phase followed by the twitches.
    rest_until : float
        End of the rest phase, on the recording's own time axis.
    min_rest : int
        Fewest rest-phase samples accepted (the learner's ``MIN_REST_SAMPLES``).
    uses_lag : bool
        Whether the rule searches ``max_lag`` samples (then the learning
        phase must be longer).
    max_lag : int
        The rule's largest lag in samples.
    margin : float
        Factor ``>= 1`` that widens each noise band about its centre.
    margin_given : object
        ``margin`` as the user gave it, for the messages.

    Returns
    -------
    phase : LearningPhase
        The prepared signals, noise bands (widened) and scale.
    inactive : tuple of str
        Motors never active in the learning phase.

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
            f"no learning-phase samples: every sample has time < rest_until = {rest_until!r} s "
            f"(the recording ends at {end!r} s)"
        )
    if uses_lag and max_lag >= n_learn:
        raise ValueError(
            f"max_lag ({max_lag}) must be smaller than the number of learning-phase samples "
            f"({n_learn}, time >= rest_until = {rest_until!r} s)"
        )

    _fit_checks.check_not_index_or_clock(recording)
    problem = _fit_checks.time_unit_problem(time)
    if problem:
        warnings.warn(f"{problem}; rest_until and the rates are read as seconds", RuntimeWarning,
                      stacklevel=3)
    with np.errstate(over="ignore", invalid="ignore"):  # overflow is reported below, by channel
        derivative = sensor_derivative(recording.sensor, time)
    _fit_checks.check_finite_derivative(derivative, recording)
    _fit_checks.check_motor_drive(recording, n_rest)
    n_min, n_max = noise_bounds(derivative[1:n_rest])
    with np.errstate(over="ignore", invalid="ignore"):
        widen = (margin - 1.0) * (n_max - n_min) / 2.0  # 0 for margin 1: the exact thesis bounds
        n_min, n_max = n_min - widen, n_max + widen
    _fit_checks.check_widened(n_min, n_max, margin_given, recording)

    d_learn = derivative[n_rest:]
    _fit_checks.check_noise_bands(n_min, n_max, d_learn, recording, rest_until)
    motor = recording.motor[n_rest:]
    active = binarize_motors(motor).any(axis=0)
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
            stacklevel=3,
        )

    scale = np.abs(d_learn).max(axis=0)
    scale = np.where(scale > 0, scale, 1.0)  # flat sensor: Q column is 0 anyway
    phase = LearningPhase(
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
