"""The reflex controller: the learned Q read backwards, from sensors to motors (eq. 10).

    M_i = sum_j Q_ij * (dS_j/dt) / max|dS_j/dt|

with ``max|dS_j/dt|`` the learner's per-sensor derivative scale. Following
the thesis (section 4.3), the derivatives are averaged over five samples
before a command is computed, and each command is held for five samples:

- *idle*: the command is 0; a collection window opens at the first sample at
  which any used sensor's derivative leaves its noise band
  ``[N_min, N_max]``;
- every ``window`` samples the derivatives collected are averaged, a new
  command is computed from them and held while the next window is collected;
- a window in which no derivative left its band sets the command back to 0
  and the controller goes idle.

``use_force=False`` drops the force sensors (columns whose name starts with
``F_``): the thesis's test of how much the reverse myotatic reflex adds.

The derivative is the learner's backward difference, the only one a
controller running online can compute.
"""

from __future__ import annotations

import numpy as np

from . import _validate as check
from .model import MOTOR_NAMES, SENSOR_NAMES


class ReflexController:
    """Closed-loop reflex controller for :func:`reflexlite.simulate`.

    Parameters
    ----------
    learner : ConnectivityLearner
        A fitted learner; its ``Q_``, noise bounds and derivative scale are used.
    sample_rate : float
        Rate at which the controller is called, in Hz.
    window : int
        Samples averaged per command, and samples each command is held.
    use_force : bool
        Use the force sensors (``F_*`` channels) as well as the length sensors.
    gain : float
        Overall gain on the commands (the thesis: 1; supraspinal modulation
        would change it, section 6.1).
    sensor_names : sequence of str
        Names of the sensor row passed to each call (the simulator's
        channels); every sensor the learner used must be among them.
    motor_names : sequence of str
        Motors the controller drives, in the simulator's order.
    """

    def __init__(self, learner, sample_rate, *, window=5, use_force=True, gain=1.0,
                 sensor_names=SENSOR_NAMES, motor_names=MOTOR_NAMES):
        if not hasattr(learner, "Q_"):
            raise ValueError("learner must be a fitted ConnectivityLearner (call fit first)")
        self.window = check.integer("window", window, minimum=1)
        self.sample_rate = check.positive("sample_rate", sample_rate)
        self.use_force = bool(use_force)
        # a negative gain would silently turn every reflex around
        self.gain = check.positive("gain", gain)
        sensor_names, motor_names = tuple(sensor_names), tuple(motor_names)
        missing = [s for s in learner.sensor_names_ if s not in sensor_names]
        if missing:
            raise ValueError(f"sensor_names lacks the learner's sensor(s) {', '.join(missing)}")
        used = [j for j, s in enumerate(learner.sensor_names_) if use_force or not s.startswith("F_")]
        self._columns = np.array([sensor_names.index(learner.sensor_names_[j]) for j in used], dtype=int)
        rows = []
        for m in motor_names:
            if m in learner.motor_names_:
                rows.append(learner.motor_names_.index(m))
            else:
                raise ValueError(f"motor_names: the learner has no motor {m!r}")
        q = np.asarray(learner.Q_, dtype=float)[np.ix_(rows, used)]
        self._weights = q / np.asarray(learner.derivative_scale_, dtype=float)[used]
        self._low = np.asarray(learner.noise_min_, dtype=float)[used]
        self._high = np.asarray(learner.noise_max_, dtype=float)[used]
        self.reset()

    def reset(self):
        """Forget all history: idle, command 0."""
        self._previous = None
        self._buffer = []
        self._outside = False
        self._collecting = False
        self.command_ = np.zeros(self._weights.shape[0])

    def __call__(self, t, sensors):
        """Next motor command from the sensor row just read (see the module docstring)."""
        s = np.asarray(sensors, dtype=float)[self._columns]
        d = np.zeros_like(s) if self._previous is None else (s - self._previous) * self.sample_rate
        self._previous = s
        outside = bool(np.any((d < self._low) | (d > self._high)))
        if not self._collecting:
            if not outside:
                return self.command_.copy()
            self._collecting = True
        self._buffer.append(d)
        self._outside |= outside
        if len(self._buffer) == self.window:
            if self._outside:
                self.command_ = self.gain * (self._weights @ np.mean(self._buffer, axis=0))
            else:
                self.command_ = np.zeros_like(self.command_)
                self._collecting = False
            self._buffer, self._outside = [], False
        return self.command_.copy()
