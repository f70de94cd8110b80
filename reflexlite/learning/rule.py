"""What every learning rule is: a parameter holder whose ``learn`` turns a twitch phase into C, A, Q.

A rule receives the :class:`~reflexlite.learning.twitch_phase.TwitchPhase`
the learner prepares and returns a :class:`RuleResult`; the learner
(:class:`~reflexlite.learning.learner.ConnectivityLearner`) sets its
matrices as ``C_``, ``A_``, ``Q_`` and ``best_lag_``.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .. import _validate as check
from ._params import Params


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
    #: Whether the rule uses ``max_lag`` (which must then be below the twitch phase's length).
    uses_lag = True

    def __init__(self):
        # a rule without parameters (the constructor's signature lists them for get_params)
        pass

    @staticmethod
    def check_threshold(threshold):
        """``threshold`` as a float in [0, 1) (the rule's cut on ``C``); a rule may cut elsewhere.

        Parameters
        ----------
        threshold : float
            The proposed threshold.

        Returns
        -------
        float
            ``threshold``, checked.
        """
        return check.in_range("threshold", threshold, 0.0, 1.0, high_open=True)

    def learn(self, phase, threshold, max_lag):  # pragma: no cover - abstract
        """Learn from a twitch phase; return a :class:`RuleResult`.

        Parameters
        ----------
        phase : TwitchPhase
            The prepared signals (:class:`~reflexlite.learning.twitch_phase.TwitchPhase`).
        threshold : float
            The cut that makes a connection, checked by :meth:`check_threshold`.
        max_lag : int
            Largest lag in samples.

        Returns
        -------
        RuleResult
        """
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
    """``(A, Q)``: ``A = strength > threshold`` and ``Q = raw`` where ``A``, else 0.

    Parameters
    ----------
    raw : ndarray, shape (M, S)
        The signed strengths (``Q`` before the cut).
    strength : ndarray, shape (M, S)
        What is cut (``|Q|`` or ``|W|``).
    threshold : float
        The cut.

    Returns
    -------
    A : ndarray of int8
        The adjacency.
    Q : ndarray
        ``raw`` where ``A``, 0 elsewhere.
    """
    A = (strength > threshold).astype(np.int8)
    return A, np.where(A == 1, raw, 0.0)
