"""One column of an animation: a recording, its body layout and joint angles, its limb panels per frame."""

from __future__ import annotations

import warnings

import numpy as np

from ..bodies.hip import BodyParams
from ._common import subscript
from .pose import BodyLayout

#: Grey of a relaxed muscle; an active one moves towards its own colour.
_RELAXED = np.array([0.78, 0.78, 0.78])


def sample_index(time, t):
    """Index of the last sample at or before each of ``t`` (the first sample before the recording)."""
    tol = 1e-9 * max(1.0, float(np.max(np.abs(time))))
    return np.clip(np.searchsorted(time, np.asarray(t) + tol, side="right") - 1, 0, time.size - 1)


class Column:
    """One recording: its layout, joint angles and the signals drawn."""

    def __init__(self, rec, title, layout, limbs):
        self.rec, self.title = rec, title
        recover = True
        if layout is None:
            layout = BodyLayout.from_metadata(rec.metadata)
            if layout is None:
                warnings.warn("the recording describes no body (metadata['model']['planar_body']); "
                              "drawing the default BodyParams()", RuntimeWarning, stacklevel=3)
                layout, recover = BodyLayout(BodyParams()), False
        self.layout = layout
        self.limbs = tuple(layout.limbs) if limbs is None else tuple(limbs)
        if not self.limbs:
            raise ValueError("limbs must name at least one limb")
        self.signals = {name: rec.channel(name) for name in rec.names}
        self.signals.update(self._angles(recover))

    def _angles(self, recover):
        wanted = [c for limb in self.limbs for c in self.layout.angle_channels(limb)]
        missing = [c for c in wanted if c not in self.signals]
        if not missing:
            return {}
        where = f"recording {self.title!r}" if self.title else "the recording"
        hint = (f"{where} lacks the joint-angle channel(s) {', '.join(missing)}; record them with "
                f"simulate(..., extra=('kinematics',))")
        if not (recover and hasattr(self.layout, "recover_angles")):
            raise ValueError(hint + " (the angles cannot be recovered without the body's geometry)")
        try:
            return self.layout.recover_angles(self.rec)
        except ValueError as exc:
            raise ValueError(f"{hint} ({exc})") from None

    def muscles(self, limb):
        return self.layout.muscles(limb)

    def angles(self, limb, k):
        return [float(self.signals[c][k]) for c in self.layout.angle_channels(limb)]

    def trace_groups(self, limb):
        """(label, channels, scale) of a limb's trace panels: activations, forces, angles."""
        muscles = self.muscles(limb)
        groups = [("activation", [f"M_{m}" for m in muscles if f"M_{m}" in self.signals], 1.0),
                  ("force (N)", [f"F_{m}" for m in muscles if f"F_{m}" in self.signals], 1.0),
                  ("angle (°)", list(self.layout.angle_channels(limb)), 180.0 / np.pi)]
        return [g for g in groups if g[1]]

    def plot_traces(self, ax, label, names, scale, shown, last):
        """Plot the signals ``names`` times ``scale`` in ``ax``; y limits fitted to the samples ``shown``."""
        values = []
        for name in names:
            muscle = name[2:]
            colour = self.layout.colour(muscle) if name[:2] in ("M_", "F_") else "0.2"
            y = scale * np.asarray(self.signals[name])
            ax.plot(self.rec.time, y, lw=1.0, color=colour,
                    label=subscript(name), ls="--" if muscle[1:].startswith("E") else "-")
            values.append(y[shown])
        _fit_ylim(ax, np.concatenate(values))
        ax.set_ylabel(label, fontsize=7)
        ax.tick_params(labelsize=6)
        ax.legend(fontsize=5, ncol=4, loc="upper left", frameon=False, handlelength=1.5)
        if last:
            ax.set_xlabel("time (s)", fontsize=7)

    def signal_max(self, prefix):
        """Largest magnitude of the signals named ``prefix...`` (a tiny positive number if none)."""
        values = [np.max(np.abs(v)) for k, v in self.signals.items() if k.startswith(prefix)]
        return max(values + [1e-12])

    def limb_artists(self, ax, limb, index, force_max, act_max):
        """Draw ``limb`` in ``ax`` over every pose of the frames' samples ``index``; its artists by name."""
        poses = [self.layout.pose(limb, self.angles(limb, k)) for k in np.unique(index)]
        pts = np.vstack([p.points() for p in poses])
        lo, hi = pts.min(axis=0), pts.max(axis=0)
        pad = 0.08 * max(hi - lo)
        ax.set_xlim(lo[0] - pad, hi[0] + pad)
        ax.set_ylim(lo[1] - pad, hi[1] + pad)
        ax.set_aspect("equal")
        ax.set_xticks([])
        ax.set_yticks([])
        title = ax.set_title("", fontsize=8)
        pose = poses[0]
        art = {"title": title, "column": self, "limb": limb, "force_max": force_max, "act_max": act_max}
        art["ground"] = ax.plot(*pose.ground.T, color="0.3", lw=5, solid_capstyle="butt")[0]
        art["chain"] = ax.plot(*pose.chain.T, color="0.45", lw=7, alpha=0.6, solid_capstyle="round")[0]
        art["muscles"] = {m: ax.plot(*pose.muscles[m].T, color=self.layout.colour(m), lw=1.5, zorder=3,
                                     marker="o", ms=2.5)[0] for m in self.muscles(limb)}
        art["hinges"] = ax.plot(*pose.hinges.T, "o", ms=7, mfc="w", mec="k", zorder=4)[0]
        return art

    def draw_limb(self, art, limb, k, t):
        """Pose ``limb``'s artists ``art`` at sample ``k`` (time ``t``); the artists changed."""
        pose = self.layout.pose(limb, self.angles(limb, k))
        art["ground"].set_data(*pose.ground.T)
        art["chain"].set_data(*pose.chain.T)
        art["hinges"].set_data(*pose.hinges.T)
        for m, line in art["muscles"].items():
            line.set_data(*pose.muscles[m].T)
            force = self.signals.get(f"F_{m}")
            act = self.signals.get(f"M_{m}")
            line.set_linewidth(1.5 + 5.0 * max(float(force[k]), 0.0) / art["force_max"]
                               if force is not None else 1.0)
            line.set_linestyle("-" if force is not None else ":")
            base = np.array(_rgb(self.layout.colour(m)))
            if act is not None:
                level = min(max(float(act[k]), 0.0) / art["act_max"], 1.0)
                line.set_color(tuple(_RELAXED + (base - _RELAXED) * (0.25 + 0.75 * level)))
            else:
                line.set_color(tuple(base))
        name = self.layout.label(limb)
        art["title"].set_text(f"{self.title + ': ' if self.title else ''}{name}, t = {t:.2f} s")
        return [art["ground"], art["chain"], art["hinges"], art["title"], *art["muscles"].values()]


def _fit_ylim(ax, values):
    """Y limits for the values within the animated span (not the whole recording)."""
    if values.size == 0:
        return
    lo, hi = float(values.min()), float(values.max())
    pad = 0.1 * (hi - lo) if hi > lo else max(1.0, abs(hi))
    ax.set_ylim(lo - pad, hi + pad)


def _rgb(colour):
    from matplotlib.colors import to_rgb

    return to_rgb(colour)
