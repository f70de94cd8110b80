"""The connectivity learner refitted on a recording up to each moment, for the animation."""

from __future__ import annotations

import warnings

import numpy as np

from .. import _validate as check
from ..bodies.hip import HIP


class ConnectivitySoFar:
    """The learner's Q refitted on the recording up to each frame (cached by sample count)."""

    def __init__(self, rec, learner, rest_until, sensors):
        from ..learning.learner import ConnectivityLearner

        if not isinstance(learner, ConnectivityLearner):
            raise ValueError(f"learner must be a ConnectivityLearner, got {type(learner).__name__}")  # noqa: TRY004
        if sensors is None:
            sensors = [s for s in HIP.sensor_names if s in rec.sensor_names] or list(rec.sensor_names)
        sensors = list(sensors)
        # no copy when nothing is left out: the refit on everything is then the very fit on the recording
        self.rec = rec if sensors == list(rec.sensor_names) else rec.select(sensors=sensors)
        self.params = learner.get_params()
        self.rest_until = check.finite("rest_until", rest_until)
        active = np.asarray(self.rec.motor != 0)
        onset = active & ~np.vstack([np.zeros((1, active.shape[1]), bool), active[:-1]])
        self._onsets = np.sort(self.rec.time[np.flatnonzero(onset.any(axis=1))])
        self._onsets = self._onsets[self._onsets >= self.rest_until]
        self._cache = {}
        self.full = self.at(self.rec.n_samples)
        self.scale = max(float(np.abs(self.full).max()), 1e-12)

    def at(self, n):
        """Q fitted on the first ``n`` samples (zeros while no fit is possible)."""
        if n not in self._cache:
            from ..learning.learner import ConnectivityLearner

            with warnings.catch_warnings():
                warnings.simplefilter("ignore", RuntimeWarning)  # motors not yet twitched
                try:
                    part = self.rec if n >= self.rec.n_samples else self.rec.time_slice(stop=self.rec.time[n])
                    q = ConnectivityLearner(**self.params).fit(part, rest_until=self.rest_until).Q_
                except ValueError:  # too few samples, or no twitch yet: nothing to learn
                    q = np.zeros((len(self.rec.motor_names), len(self.rec.sensor_names)))
            self._cache[n] = np.array(q, dtype=float)
        return self._cache[n]

    def twitches_by(self, t):
        """Twitches (motor onsets after the rest phase) begun by time ``t``."""
        return int(np.searchsorted(self._onsets, t, side="right"))
