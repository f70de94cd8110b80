"""Scores beyond the check: selectivity, learning curves, and two learned tables' opposite signs.

The check itself (the strict verdict, the per-entry ``score``, the counts of
wrong, missing and false connections) is
:meth:`reflexlite.expected.table.ExpectedTable.check`. The functions here take
an expected sign matrix (an :class:`~reflexlite.expected.table.ExpectedTable`'s
``signs``) as input, so they apply to any body whose expected connections can
be written down.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .. import _validate as check

__all__ = ["LearningCurve", "learning_curve", "opposite_signs", "selectivity"]


def _expected(expected, shape):
    exp = check.finite_array("expected", expected, ndim=2)
    if exp.shape != shape:
        raise ValueError(f"expected has shape {exp.shape}, the strengths {shape}")
    connected = exp != 0
    if connected.all() or not connected.any():
        raise ValueError("expected must hold both connected (non-zero) and unconnected (zero) entries")
    return connected


def selectivity(strength, expected, *, signed=False):
    """Area under the ROC curve separating expected connections from unconnected pairs.

    Parameters
    ----------
    strength : array_like, shape (M, S)
        Any connection strength (its magnitude is used): a learner's ``C_``
        (what its rule thresholds) or ``Q_``.
    expected : array_like, shape (M, S)
        Expected signs; non-zero marks an expected connection.
    signed : bool, default False
        Score an expected connection by ``sign(expected) * strength``
        instead of ``|strength|``, so one learned with the wrong sign ranks
        below every unconnected pair. Needs a signed strength (``Q_``).

    Returns
    -------
    float
        The probability that an expected connection's ``|strength|``
        exceeds an unconnected pair's, ties counting one half (the
        Mann-Whitney statistic divided by the number of pairs): 1 when a
        threshold could separate them perfectly, 0.5 for no better than
        chance. Unless ``signed``, it ignores signs: see
        :class:`~reflexlite.expected.table.ConnectivityCheck` for those.
    """
    raw = check.finite_array("strength", strength, ndim=2)
    connected = _expected(expected, raw.shape)
    values = np.abs(raw)
    pos, neg = values[connected], values[~connected]
    if signed:
        pos = (np.sign(np.asarray(expected, dtype=float)) * raw)[connected]
    # Rank-based U statistic with average ranks for ties.
    both = np.concatenate([pos, neg])
    order = np.argsort(both, kind="mergesort")
    ranks = np.empty(both.size)
    sorted_values = both[order]
    starts = np.flatnonzero(np.r_[True, sorted_values[1:] != sorted_values[:-1]])
    ends = np.r_[starts[1:], both.size]
    for a, b in zip(starts, ends):
        ranks[order[a:b]] = 0.5 * (a + b - 1) + 1.0
    u = ranks[: pos.size].sum() - pos.size * (pos.size + 1) / 2.0
    return float(u / (pos.size * neg.size))


@dataclass(frozen=True, eq=False)
class LearningCurve:
    """Selectivity of a rule's weights against time.

    Attributes
    ----------
    time : ndarray, shape (K,)
        Seconds, on the recording's time axis.
    selectivity : ndarray, shape (K,)
        :func:`selectivity` of the weights at each time.
    sign_agreement : ndarray, shape (K,)
        Fraction of the expected connections whose weight has the expected
        sign at each time.
    """

    time: np.ndarray
    selectivity: np.ndarray
    sign_agreement: np.ndarray

    def plot(self, ax=None):
        """Plot both curves against time; returns the axes.

        Parameters
        ----------
        ax : matplotlib.axes.Axes, optional
            The axes to draw on; default the current ones.

        Returns
        -------
        matplotlib.axes.Axes
            The axes drawn on.
        """
        import matplotlib.pyplot as plt

        ax = plt.gca() if ax is None else ax
        ax.plot(self.time, self.selectivity, label="selectivity (ROC AUC)")
        ax.plot(self.time, self.sign_agreement, label="expected signs right")
        ax.set_xlabel("time (s)")
        ax.set_ylim(-0.02, 1.02)
        ax.legend(loc="lower right")
        return ax


def learning_curve(learner, expected):
    """The learning curve of a fitted learner whose rule records its weights (``"hebbian"``).

    Parameters
    ----------
    learner : ConnectivityLearner
        Fitted, with ``history_time_`` and ``history_Q_``.
    expected : array_like, shape (M, S)
        Expected signs.

    Returns
    -------
    LearningCurve
    """
    if not hasattr(learner, "history_Q_"):
        rule = getattr(getattr(learner, "rule_", None), "name", None)
        raise ValueError(f"learner has no recorded weights (rule {rule!r}); the 'hebbian' rule records them")
    history = np.asarray(learner.history_Q_, dtype=float)
    exp = np.asarray(expected)
    _expected(exp, history.shape[1:])
    connected = exp != 0
    auc = np.array([selectivity(q, exp) for q in history])
    agree = np.array([np.mean(np.sign(q)[connected] == exp[connected]) for q in history])
    return LearningCurve(np.asarray(learner.history_time_, dtype=float), auc, agree)


def opposite_signs(q_a, q_b, motor_names, sensor_names):
    """Connections that two learned matrices both find but with opposite signs.

    Parameters
    ----------
    q_a, q_b : array_like, shape (M, S)
        Learned ``Q`` matrices (0 = no connection).
    motor_names, sensor_names : sequence of str
        Row and column labels.

    Returns
    -------
    list of (str, str, float, float)
        ``(motor, sensor, q_a, q_b)`` for each such entry, in row-major order.
    """
    a = check.finite_array("q_a", q_a, ndim=2)
    b = check.finite_array("q_b", q_b, ndim=2)
    if a.shape != b.shape or a.shape != (len(motor_names), len(sensor_names)):
        raise ValueError(f"q_a {a.shape} and q_b {b.shape} must both be (motors, sensors) = "
                         f"{(len(motor_names), len(sensor_names))}")
    rows, cols = np.nonzero((a != 0) & (b != 0) & (np.sign(a) != np.sign(b)))
    return [(motor_names[i], sensor_names[j], float(a[i, j]), float(b[i, j])) for i, j in zip(rows, cols)]
