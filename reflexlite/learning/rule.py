"""What every learning rule receives and returns."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .. import _validate as check
from ._params import Params


@dataclass(frozen=True, eq=False)
class LearningPhase:
    """The learning-phase signals, prepared once by :class:`~reflexlite.learning.learner.ConnectivityLearner`.

    Attributes
    ----------
    time : ndarray, shape (T,)
        Sample times of the learning phase, s.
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
        ``max_t |derivative|`` over the learning phase, 1 for a flat sensor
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
    def motor_step(self):
        """Per-sample motor change ``M(t) - M(t - 1)``, shape (T, M)."""
        return np.diff(self.motor, axis=0, prepend=self.motor_before[None, :])


@dataclass(frozen=True, eq=False)
class RuleResult:
    """What a rule learned.

    Attributes
    ----------
    C : ndarray, shape (M, S)
        The quantity the rule thresholds (the thesis: eq. 7's connectivity).
    A : ndarray of int8, shape (M, S)
        Adjacency, 1 where ``C > threshold``.
    Q : ndarray, shape (M, S)
        Signed strength, 0 where ``A`` is 0; positive = excitatory.
    best_lag : ndarray of int, shape (M, S)
        The lag (samples) that made each entry, as the rule defines it.
    extra : dict
        Further learned attributes, names ending in ``_`` (e.g. a learning
        curve), set on the learner as they are.
    """

    C: np.ndarray
    A: np.ndarray
    Q: np.ndarray
    best_lag: np.ndarray
    extra: dict = field(default_factory=dict)


class Rule(Params):
    """Base of a learning rule: a parameter holder with ``learn(phase, threshold, max_lag)``.

    Subclasses set :attr:`name` and :attr:`default_threshold`, store their
    constructor arguments unchecked and validate them in :meth:`learn`.
    """

    #: Name in :data:`reflexlite.learning.learner.RULES` and in the JSON output.
    name = ""
    #: Threshold used when the learner's ``threshold`` is ``None``.
    default_threshold = 0.0
    #: Lag used when the learner's ``max_lag`` is ``None``.
    default_max_lag = 0
    #: Whether the rule uses ``max_lag`` (which must then be below the learning phase's length).
    uses_lag = True

    @staticmethod
    def check_threshold(threshold):
        """``threshold`` as a float in [0, 1) (the rule's cut on ``C``)."""
        return check.in_range("threshold", threshold, 0.0, 1.0, high_open=True)

    def learn(self, phase, threshold, max_lag):  # pragma: no cover - abstract
        """Learn from a :class:`LearningPhase`; return a :class:`RuleResult`."""
        raise NotImplementedError


def non_negative_threshold(threshold):
    """``threshold`` as a float >= 0 (a rule whose cut is not a fraction: ``|Q|`` or ``|W|``).

    Parameters
    ----------
    threshold : float
        The proposed threshold.

    Returns
    -------
    float
        ``threshold``, checked.

    Raises
    ------
    ValueError
        If ``threshold`` is negative or not a finite number.
    """
    return check.non_negative("threshold", threshold)


def thresholded(raw, strength, threshold):
    """``(A, Q)``: ``A = strength > threshold`` and ``Q = raw`` where ``A``, else 0."""
    A = (strength > threshold).astype(np.int8)
    return A, np.where(A == 1, raw, 0.0)
