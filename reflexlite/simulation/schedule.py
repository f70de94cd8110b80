"""Piecewise-constant activation schedules for the muscles of a body.

A :class:`Schedule` says which activation every muscle has on each interval
``[breaks[k], breaks[k+1])``. The simulator restarts the ODE solver at every
break, so the right-hand side never sees a discontinuous input.

Its columns are a body's actuators (``model.names.actuators``), by default
the hip's (:data:`reflexlite.bodies.hip.HIP`): ``RQ, RB, LQ, LB`` are the leg
muscles (Quadriceps and Biceps femoris of the right and left leg); ``RE1,
RE2, LE1, LE2`` are the external muscles Ext1 (in front, pulls the thigh
forward, stretches the Biceps) and Ext2 (behind, pulls it back, stretches
the Quadriceps). The six-muscle leg's are ``RHF, ..., LHAM`` then ``RE1, ...,
LE4``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .. import _validate as check
from ..bodies.hip import HIP


def _actuator_index(name, actuators):
    try:
        return actuators.index(name)
    except ValueError:
        raise ValueError(f"unknown muscle {name!r}; known muscles: {', '.join(actuators)}") from None


def _actuator_names(actuators):
    if isinstance(actuators, str):
        raise ValueError(f"actuators must be a sequence of muscle names, got the string {actuators!r}")
    try:
        names = tuple(actuators)
    except TypeError:
        raise ValueError(f"actuators must be a sequence of muscle names, got {actuators!r}") from None
    if not names or not all(isinstance(n, str) and n for n in names) or len(set(names)) != len(names):
        raise ValueError(f"actuators must be distinct non-empty muscle names, got {names!r}")
    return names


@dataclass(frozen=True, eq=False)
class Schedule:  # dataclass fields: numpydoc ignore=PR02
    """Piecewise-constant activations of all the muscles of a body.

    Parameters
    ----------
    breaks : array_like, shape (K + 1,)
        Interval boundaries in seconds: ``breaks[0] == 0``, strictly increasing.
    levels : array_like, shape (K, len(actuators))
        ``levels[k]`` holds on ``[breaks[k], breaks[k+1])``; columns follow
        ``actuators``.
    actuators : sequence of str
        The muscles, in column order: a body's ``names.actuators``; default
        the hip's, :data:`~reflexlite.bodies.hip.HIP`'s.

    See Also
    --------
    Schedule.from_segments : build one from ``(duration, {muscle: level})`` pairs.
    """

    breaks: np.ndarray
    levels: np.ndarray
    actuators: tuple = HIP.actuators

    def __post_init__(self):
        actuators = _actuator_names(self.actuators)
        breaks = check.finite_array("breaks", self.breaks, ndim=1).copy()
        levels = check.finite_array("levels", self.levels, ndim=2).copy()
        if breaks.size < 2:
            raise ValueError(f"breaks needs at least two boundaries, got {breaks.size}")
        if breaks[0] != 0.0:
            raise ValueError(f"breaks must start at 0, got breaks[0] = {breaks[0]}")
        steps = np.diff(breaks)
        if np.any(steps <= 0):
            k = int(np.argmax(steps <= 0))
            raise ValueError(
                f"breaks must be strictly increasing (every duration positive): "
                f"breaks[{k + 1}] = {breaks[k + 1]} <= breaks[{k}] = {breaks[k]}"
            )
        if levels.shape != (breaks.size - 1, len(actuators)):
            raise ValueError(
                f"levels must have shape ({breaks.size - 1}, {len(actuators)}) "
                f"(one row per interval, one column per muscle), got {levels.shape}"
            )
        breaks.setflags(write=False)
        levels.setflags(write=False)
        object.__setattr__(self, "breaks", breaks)
        object.__setattr__(self, "levels", levels)
        object.__setattr__(self, "actuators", actuators)

    @classmethod
    def from_segments(cls, segments, actuators=HIP.actuators):
        """Build a schedule from consecutive ``(duration, {muscle: level})`` pairs.

        Muscles not named in a segment are relaxed (activation 0); the
        columns are ``actuators`` (default the hip's).

        Parameters
        ----------
        segments : iterable of (float, dict of str to float)
            Consecutive intervals: a duration in s (positive) and the levels
            of the muscles active during it.
        actuators : sequence of str
            The muscles, in column order; default the hip's, :data:`~reflexlite.bodies.hip.HIP`'s.

        Returns
        -------
        Schedule
            One interval per segment, starting at 0.

        Raises
        ------
        ValueError
            If ``segments`` is empty, a segment is not a ``(duration, dict)``
            pair, a duration is not positive, a level is not finite or a
            muscle is not one of ``actuators``.

        Examples
        --------
        >>> s = Schedule.from_segments([(1.0, {}), (0.5, {"RQ": 2.0}), (5.0, {})])
        >>> float(s.duration)
        6.5
        """
        segments = list(segments)
        if not segments:
            raise ValueError("segments must contain at least one (duration, levels) pair")
        actuators = _actuator_names(actuators)
        durations = []
        levels = np.zeros((len(segments), len(actuators)))
        for k, seg in enumerate(segments):
            try:
                duration, mapping = seg
            except (TypeError, ValueError):
                raise ValueError(f"segments[{k}] must be a (duration, levels) pair, got {seg!r}") from None
            durations.append(check.positive(f"segments[{k}] duration", duration))
            if not isinstance(mapping, dict):
                raise ValueError(f"segments[{k}] levels must be a dict {{muscle: level}}, got {mapping!r}")
            for name, value in mapping.items():
                level = check.finite(f"segments[{k}] level of {name}", value)
                levels[k, _actuator_index(name, actuators)] = level
        return cls(np.concatenate([[0.0], np.cumsum(durations)]), levels, actuators)

    @classmethod
    def constant(cls, duration, levels=None, actuators=HIP.actuators):
        """One interval of ``duration`` seconds with fixed ``{muscle: level}``.

        Parameters
        ----------
        duration : float
            Length of the interval in s (positive).
        levels : dict of str to float, optional
            Activations of the muscles active throughout; default none (all
            relaxed).
        actuators : sequence of str
            The muscles, in column order; default the hip's, :data:`~reflexlite.bodies.hip.HIP`'s.

        Returns
        -------
        Schedule
            A one-interval schedule.

        Raises
        ------
        ValueError
            As :meth:`from_segments`, for a non-positive ``duration`` or an
            unknown muscle.
        """
        return cls.from_segments([(duration, levels or {})], actuators)

    @property
    def duration(self):  # property: numpydoc ignore=RT01
        """Total length of the schedule in seconds."""
        return float(self.breaks[-1])

    def column(self, name):
        """Levels of one muscle, one per interval.

        Parameters
        ----------
        name : str
            A muscle of ``actuators``.

        Returns
        -------
        ndarray, shape (K,)
            Its level on each interval (a read-only view of ``levels``).

        Raises
        ------
        ValueError
            If ``name`` is not one of the schedule's muscles.
        """
        return self.levels[:, _actuator_index(name, self.actuators)]

    def level_at(self, t):
        """Activations of all muscles at time(s) ``t`` (right-continuous).

        Parameters
        ----------
        t : float or array_like
            Times in ``[0, duration]``; ``duration`` itself gets the last level.

        Returns
        -------
        ndarray, shape (len(actuators),) or (len(t), len(actuators))
        """
        t = np.asarray(t, dtype=float)
        if np.any(~np.isfinite(t)) or np.any(t < 0) or np.any(t > self.duration):
            raise ValueError(f"t must lie in [0, {self.duration}], got {t}")
        k = np.searchsorted(self.breaks, t, side="right") - 1
        return self.levels[np.minimum(k, len(self.levels) - 1)]

    def then(self, other):
        """The concatenation of two schedules: this one, then ``other``.

        Parameters
        ----------
        other : Schedule
            Follows this schedule, its times shifted by ``duration``.

        Returns
        -------
        Schedule
            Both schedules' intervals, lasting the sum of their durations.

        Raises
        ------
        ValueError
            If ``other`` is not a Schedule or has other muscles (actuators).
        """
        if not isinstance(other, Schedule):
            raise ValueError(f"other must be a Schedule, got {type(other).__name__}")
        if other.actuators != self.actuators:
            raise ValueError("other must have the same muscles (actuators) as this schedule")
        breaks = np.concatenate([self.breaks, self.duration + other.breaks[1:]])
        return Schedule(breaks, np.vstack([self.levels, other.levels]), self.actuators)

    def merged(self):
        """The same schedule with adjacent equal intervals joined (fewer solver restarts).

        Returns
        -------
        Schedule
            The same activations at every time, in as few intervals as possible.
        """
        keep = np.ones(len(self.levels), dtype=bool)
        keep[1:] = np.any(self.levels[1:] != self.levels[:-1], axis=1)
        starts = self.breaks[:-1][keep]
        return Schedule(np.append(starts, self.duration), self.levels[keep], self.actuators)

    def __repr__(self):
        return f"Schedule({len(self.levels)} intervals, {self.duration:g} s)"
