"""Figures of Experiment 3: Q with the ECCEROBOT muscle model (Fig. 11) and its difference from Fig. 8."""

from __future__ import annotations

import numpy as np

from ._common import new_figure, subscript
from .experiment1 import fig8_connectivity


def fig11_eccerobot_connectivity(learner, fig=None):
    """Figure 11: A and Q learned with the ECCEROBOT muscle model."""
    return fig8_connectivity(learner, fig, title="Quantified Adjacency Matrix with ECCEROBOT Muscle Model")


def fig11_difference(hill, eccerobot, fig=None):
    """Sign of Q with ECCEROBOT muscles minus sign of Q with Hill muscles (Fig. 11 vs Fig. 8).

    Parameters
    ----------
    hill, eccerobot : ConnectivityLearner
        Fitted learners with the same motors and sensors.
    fig : Figure, optional
    """
    if tuple(hill.sensor_names_) != tuple(eccerobot.sensor_names_) or tuple(hill.motor_names_) != tuple(
        eccerobot.motor_names_
    ):
        raise ValueError("hill and eccerobot must have the same motor and sensor names")
    fig = new_figure((6.5, 3.5)) if fig is None else fig
    ax = fig.add_subplot()
    diff = eccerobot.sign_matrix() - hill.sign_matrix()
    ax.imshow(diff, cmap="coolwarm_r", vmin=-2, vmax=2)
    for i in range(diff.shape[0]):
        for j in range(diff.shape[1]):
            if diff[i, j]:
                ax.text(j, i, f"{diff[i, j]:+d}", ha="center", va="center", fontsize=8)
    ax.set_xticks(range(diff.shape[1]), [subscript(s) for s in hill.sensor_names_])
    ax.set_yticks(range(diff.shape[0]), [subscript(m) for m in hill.motor_names_])
    ax.set_title("sign(Q) ECCEROBOT − sign(Q) Hill")
    return fig
