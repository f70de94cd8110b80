"""Learning rules compared on one recording, as recorded and under sensor delay and sensor noise.

:func:`compare_rules` fits every rule of :data:`reflexlite.learning.learner.RULES`
(each with its defaults) to a recording and to variants of it, and scores
each fit against an expected sign table: the per-entry ``score`` and the
strict check of :meth:`~reflexlite.expected.table.ExpectedTable.check`, and the
:func:`~reflexlite.expected.scores.selectivity` of what the rule thresholds (its
``C_``) and of its signed ``Q_``. The variants:

- :func:`delayed`: every sensor ``d`` samples late, exactly what a delayed
  sensor records (the first value repeated);
- :func:`with_sensor_noise`: white Gaussian noise added to every sensor,
  its standard deviation a fraction of that sensor's range over the
  recording (so that one level means the same for a force in N and a length
  in m, and on any body), drawn from a seeded generator.

The noise bands come from the variant's own rest phase, as they would on a
robot whose sensors are noisy.
"""

from __future__ import annotations

# Every bad input raises ValueError, even a wrong type (the package's convention).
# ruff: noqa: TRY004
import warnings

import numpy as np

from .. import _validate as check
from ..expected.scores import selectivity
from ..expected.thesis import thesis_table
from ..learning.learner import RULES, ConnectivityLearner, seeded_rule
from ..recording.record import Recording

__all__ = ["compare_rules", "delayed", "first_window", "fit_rule", "summarize", "with_sensor_noise"]


def delayed(recording, samples):
    """``recording`` with every sensor ``samples`` samples late (the first value repeated before it).

    Parameters
    ----------
    recording : Recording
        The recording to delay.
    samples : int
        The delay in samples, ``>= 0`` and below the recording's length.

    Returns
    -------
    Recording
        A new recording: same time and motors, the sensors shifted.

    Raises
    ------
    ValueError
        If ``samples`` is negative, not an integer or not shorter than the recording.
    """
    d = check.integer("samples", samples, minimum=0)
    if d >= recording.n_samples:
        raise ValueError(f"samples ({d}) must be smaller than the recording's {recording.n_samples} samples")
    sensor = np.vstack([np.repeat(recording.sensor[:1], d, axis=0),
                        recording.sensor[: recording.n_samples - d]])
    return Recording(recording.time, recording.motor, sensor, recording.motor_names, recording.sensor_names)


def with_sensor_noise(recording, level, rng):
    """``recording`` plus white Gaussian sensor noise of ``level`` times each sensor's range.

    Parameters
    ----------
    recording : Recording
        The clean recording.
    level : float
        Standard deviation as a fraction of each sensor's peak-to-peak range
        over the recording, ``>= 0``.
    rng : numpy.random.Generator
        The source of the noise.

    Returns
    -------
    Recording
        A new recording: same time and motors, noisy sensors.

    Raises
    ------
    ValueError
        If ``level`` is negative or ``rng`` is not a Generator.
    """
    level = check.non_negative("level", level)
    if not isinstance(rng, np.random.Generator):
        raise ValueError(f"rng must be a numpy.random.Generator, got {type(rng).__name__}")
    sigma = level * np.ptp(recording.sensor, axis=0)
    sensor = recording.sensor + rng.standard_normal(recording.sensor.shape) * sigma[None, :]
    return Recording(recording.time, recording.motor, sensor, recording.motor_names, recording.sensor_names)


def fit_rule(recording, rule, *, rest_until, seed=0):
    """The learner of ``rule`` with its defaults, fitted (the Hebbian rule's weights seeded with ``seed``).

    Parameters
    ----------
    recording : Recording
        The twitch recording to learn from.
    rule : str or rule object
        ``"hebbian"`` (a :class:`~reflexlite.learning.HebbianRule` seeded with ``seed``), or
        anything :class:`ConnectivityLearner` takes as its ``rule``.
    rest_until : float
        End of the initial rest in s (passed to :meth:`ConnectivityLearner.fit`).
    seed : int
        Seed of the Hebbian rule's initial weights.

    Returns
    -------
    ConnectivityLearner
        The fitted learner.
    """
    chosen = seeded_rule(rule, seed)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)  # a motor that never twitched: its row is 0 anyway
        return ConnectivityLearner(rule=chosen).fit(recording, rest_until=rest_until)


def _scores(learner, expected):
    check_ = expected.check(learner)
    want = check_.expected
    return {
        "score": check_.score,
        "correct": check_.correct,
        "wrong_signs": check_.wrong_signs,
        "missing_connections": check_.missing_connections,
        "false_connections": check_.false_connections,
        "selectivity": selectivity(learner.C_, want),
        "signed_selectivity": selectivity(learner.Q_, want, signed=True),
        "learned": check_.learned.tolist(),
    }


def _noise_rng(seed):
    # child 3 of the seed's SeedSequence: the protocol draws from children 0-2
    return np.random.default_rng(np.random.SeedSequence(int(seed), spawn_key=(3,)))


def compare_rules(recording, expected, *, rest_until, seed=0, delays=(), noise=()):
    """Every rule on ``recording`` and its delayed and noisy variants, scored against an expected table.

    Parameters
    ----------
    recording : Recording
        Rest (noise) phase, then the twitches.
    expected : ExpectedTable, Prediction or str
        The signs to score against (``.check(learner)``); a muscle-model
        name (``"hill"``, ...) stands for the thesis's table of that muscle
        (:func:`~reflexlite.expected.thesis.thesis_table`).
    rest_until : float
        End of the rest phase, s.
    seed : int
        Seeds the Hebbian rule's initial weights and the sensor noise.
    delays : sequence of int
        Sensor delays in samples, one variant each.
    noise : sequence of float
        Noise levels (fractions of each sensor's range), one variant each.

    Returns
    -------
    dict
        ``{condition: {rule: scores}}`` with the conditions ``"as recorded"``,
        ``"delay {d}"`` and ``"noise {level:g}"``; scores: ``score``,
        ``correct``, ``wrong_signs``, ``missing_connections``,
        ``false_connections``, ``selectivity`` (of ``C_``),
        ``signed_selectivity`` (of ``Q_``) and ``learned`` (the sign matrix).
    """
    expected = thesis_table(expected) if isinstance(expected, str) else expected
    variants = {"as recorded": recording}
    variants.update({f"delay {int(d)}": delayed(recording, d) for d in delays})
    rng = _noise_rng(seed)
    variants.update({f"noise {float(x):g}": with_sensor_noise(recording, x, rng) for x in noise})
    return {label: {rule: _scores(fit_rule(rec, rule, rest_until=rest_until, seed=seed), expected)
                    for rule in RULES}
            for label, rec in variants.items()}


def summarize(records):
    """Means over seeds of :func:`compare_rules` outputs, per condition and rule.

    Parameters
    ----------
    records : sequence of dict
        :func:`compare_rules` outputs (one per seed or recording), all with
        the same conditions.

    Returns
    -------
    dict
        ``{condition: {rule: {"runs", "correct", "score", "selectivity",
        "signed_selectivity"}}}``: the number of records, how many were
        strictly correct, and the mean score and selectivities.
    """
    records = list(records)
    if not records:
        raise ValueError("records is empty: nothing to summarize")
    out = {}
    for condition, by_rule in records[0].items():
        out[condition] = {}
        for rule in by_rule:
            runs = [r[condition][rule] for r in records]
            out[condition][rule] = {"runs": len(runs), "correct": sum(bool(s["correct"]) for s in runs),
                                    **{k: float(np.mean([s[k] for s in runs]))
                                       for k in ("score", "selectivity", "signed_selectivity")}}
    return out


def first_window(learner, recording, **controller):
    """The reflex controller's first window on an open-loop ``recording`` of a stretch.

    Until its first window ends the controller commands nothing, so in
    closed loop the body moves exactly as without it: the first window (and
    its command) read off the open-loop recording are those of the closed
    loop, and the sign of every part of it is independent of the gain.

    Parameters
    ----------
    learner : ConnectivityLearner
        Fitted.
    recording : Recording
        The stretch without reflexes (e.g. :func:`reflexlite.simulation.simulate` of
        :func:`reflexlite.protocol.stimulus.reflex_stimulus`), its sensors at the
        learner's sample rate.
    **controller
        :class:`~reflexlite.reflex.ReflexController` options.

    Returns
    -------
    ReflexWindow or None
        None if no derivative ever leaves its noise band.
    """
    from ..reflex import ReflexController

    ctrl = ReflexController(learner, sensor_names=recording.sensor_names, motor_names=recording.motor_names,
                            **controller)
    for t, row in zip(recording.time, recording.sensor):
        ctrl(t, row)
        if ctrl.windows_:
            return ctrl.windows_[0]
    return None
