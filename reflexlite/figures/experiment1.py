"""Figures of Experiment 1 (and the connectivity matrices of Experiments 2 and 3)."""

from __future__ import annotations

import numpy as np

from ._common import new_figure, subscript


def fig5_motor_activity(recording, fig=None):
    """Figure 5: motor activity of every motor through the learning stage.

    Parameters
    ----------
    recording : Recording
        The learning stage.
    fig : matplotlib.figure.Figure, optional

    Returns
    -------
    Figure
    """
    fig = new_figure((8, 6)) if fig is None else fig
    axes = fig.subplots(len(recording.motor_names), 1, sharex=True, squeeze=False)[:, 0]
    for ax, name in zip(axes, recording.motor_names):
        ax.plot(recording.time, recording.channel(name), color="tab:red", lw=0.8)
        ax.set_ylabel(subscript(name))
    axes[0].set_title("Motor activity during SMT")
    axes[-1].set_xlabel("Time (s)")
    return fig


def fig8_connectivity(learner, fig=None, *, title="Quantified Adjacency Matrix"):
    """Figure 8: adjacency A (left) and quantified connectivity Q (right).

    Rows are motors, columns sensors. Black: excitatory (Q > 0); white:
    inhibitory (Q < 0); grey: no connection. Values are written in the cells.

    Parameters
    ----------
    learner : ConnectivityLearner
        A fitted learner.
    fig : matplotlib.figure.Figure, optional
    title : str
        Title of the Q panel (Figures 10 and 11 reuse this function).

    Returns
    -------
    Figure
    """
    fig = new_figure((12, 4)) if fig is None else fig
    ax_a, ax_q = fig.subplots(1, 2)
    a, q = np.asarray(learner.A_), np.asarray(learner.Q_)
    sign = np.sign(q) * a
    # grey background, black excitatory, white inhibitory (the thesis's code)
    shade = np.where(sign > 0, 0.0, np.where(sign < 0, 1.0, 0.6))
    for ax, values, fmt, name in ((ax_a, a, "{:d}", "Adjacency Matrix"), (ax_q, q, "{:+.2f}", title)):
        ax.imshow(shade if ax is ax_q else np.where(a > 0, 0.0, 0.6), cmap="gray", vmin=0, vmax=1)
        for i in range(values.shape[0]):
            for j in range(values.shape[1]):
                colour = "white" if (shade[i, j] == 0.0 if ax is ax_q else a[i, j]) else "black"
                ax.text(j, i, fmt.format(int(values[i, j]) if ax is ax_a else values[i, j]),
                        ha="center", va="center", fontsize=7, color=colour)
        ax.set_xticks(range(len(learner.sensor_names_)), [subscript(s) for s in learner.sensor_names_])
        ax.set_yticks(range(len(learner.motor_names_)), [subscript(m) for m in learner.motor_names_])
        ax.set_title(name)
    return fig


def fig9_reflex_response(reflex, fig=None):
    """Figure 9: reflex response to an external stretch of a leg muscle (the right Quadriceps).

    Panels, top to bottom: the external load (N), the stretched muscle's
    length (cm) and force (N), its motor command and its antagonist's; the
    dashed lines repeat the response without the force sensors.

    Parameters
    ----------
    reflex : ReflexTest
    fig : matplotlib.figure.Figure, optional

    Returns
    -------
    Figure
    """
    from ..expected import ANTAGONIST

    fig = new_figure((6, 8)) if fig is None else fig
    m = reflex.stretched
    load = f"F_{m[0]}E{2 if m[1] == 'Q' else 1}"  # Ext2 stretches a Quadriceps, Ext1 a Biceps
    rows = [(load, "Load (N)", 1.0), (f"L_{m}", subscript(f"L_{m}") + " (cm)", 100.0),
            (f"F_{m}", subscript(f"F_{m}") + " (N)", 1.0), (f"M_{m}", subscript(f"M_{m}"), 1.0),
            (f"M_{ANTAGONIST[m]}", subscript(f"M_{ANTAGONIST[m]}"), 1.0)]
    axes = fig.subplots(len(rows), 1, sharex=True)
    for ax, (name, label, scale) in zip(axes, rows):
        ax.plot(reflex.recording.time, scale * reflex.recording.channel(name), color="tab:blue",
                label="all sensors")
        ax.plot(reflex.ablated.time, scale * reflex.ablated.channel(name), color="tab:orange", ls="--",
                label="without force sensors")
        ax.set_ylabel(label)
    axes[0].set_title(("Quadriceps" if m[1] == "Q" else "Biceps") + " Femoris Reaction")
    axes[0].legend(fontsize=7, loc="lower right")
    axes[-1].set_xlabel("Time (s)")
    return fig
