"""The reflex controller: the learned Q read backwards, from sensors to motors (eq. 10).

    M_i = sum_j Q_ij * (dS_j/dt) / max(dS_j/dt)

with ``max(dS_j/dt)`` the learner's per-sensor derivative scale. The thesis
(section 4.3): "we compute the motor activity based on an average of five
samples of the sensor derivative signals. The collection of the five samples
starts as soon as one derivative is identified that goes above the
thresholds [...]. The motor signal is kept constant for the next five
samples, time at which sensor readings are averaged and a new motor signal is
computed." So:

- *idle* until the first sample at which any sensor's derivative leaves its
  noise band ``[N_min, N_max]``; the command is 0 until then;
- from that sample on, every ``window`` samples the derivatives collected are
  averaged, a new command is computed from them and held while the next
  window is collected, for as long as the test lasts.

The thesis has no rule that sends the controller back to idle.
``idle_reset=True`` adds one for comparison (the first implementation's): a
window in which no derivative left its band sets the command to 0 and the
controller waits for the next out-of-band sample.

*Force ablation* (``use_force=False``, the thesis's test of what the reverse
myotatic reflex adds): the weights of the force sensors (names starting with
``F_``) are set to 0 and nothing else changes; the band test still looks at
every sensor, so the controller acts at the same samples.

*Units of Q* (``q_units``). Eq. 10 carries no gain, and the thesis does not
say in which units eqs. 9 and 10 were evaluated. The learner evaluates eq. 9
with consistent units (``Q_`` is then independent of the sample rate). Read
with the integrals over time in seconds but the derivatives as changes per
sample, which is what a script summing sampled signals computes, eq. 9 gives
``Q_ * sample_rate`` instead, while eq. 10's ratio ``dS/max(dS)`` does not
depend on the units. This *per-sample* reading is the default: with it the
first reflex command of Experiment 1 is about 1.9 (the thesis's Figure 9:
about 2) and the force sensors add about 0.25 motor units to the drop of
the second command (the thesis: 0.25), two numbers the reading was not fitted
to. It predicts that the commands scale with the learning recording's sample
rate: at 40 Hz they are twice as large as at 20 Hz. ``q_units="si"``
uses ``Q_`` as learned (commands about 20 times smaller at 20 Hz).

*Command limit* (``limit``). Eq. 10 has none. The command sent to the
motors is clipped to ``[-limit, limit]``; the windows log eq. 10's value.
With ``limit=None`` nothing is clipped. A limit stands for a drive's
current limit: it keeps a loop whose commands grow without bound (the
ECCEROBOT reflex test) bounded, and simulable in reasonable time.

The derivative is the learner's backward difference, the only one a
controller running online can compute.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from . import _validate as check
from .bodies.hip import HIP
from .channels import FORCE, LENGTH

#: Readings of the units of eq. 9, see the module docstring.
Q_UNITS = ("per-sample", "si")


@dataclass(frozen=True, eq=False)
class ReflexWindow:
    """One window of the reflex controller: what it averaged and what it commanded.

    Attributes
    ----------
    start : float
        Time of the window's first sample, s.
    time : float
        Time of its last sample, at which the new command is computed and
        from which it is held, s.
    derivative : ndarray, shape (S,)
        Mean sensor derivative over the window (sensor units per s), in the
        order of ``sensor_names``.
    contributions : ndarray, shape (M, S)
        ``contributions[i, j]``: sensor ``j``'s share of motor ``i``'s
        command; each command is the sum of its row.
    outside : bool
        Whether any derivative left its noise band during the window.
    motor_names, sensor_names : tuple of str
    """

    start: float
    time: float
    derivative: np.ndarray
    contributions: np.ndarray
    outside: bool
    motor_names: tuple
    sensor_names: tuple

    @property
    def command(self):  # property: numpydoc ignore=RT01
        """The command computed at the window's end, one per motor (0 after an idle reset)."""
        return self.contributions.sum(axis=1)

    def part(self, prefix):
        """Sum of the contributions of the sensors whose name starts with ``prefix``, per motor.

        Parameters
        ----------
        prefix : str
            A sensor-name prefix, e.g. ``"L_"``.

        Returns
        -------
        ndarray, shape (M,)
            The contributions of those sensors to each motor's command.
        """
        cols = [j for j, s in enumerate(self.sensor_names) if s.startswith(prefix)]
        return self.contributions[:, cols].sum(axis=1)

    @property
    def length_part(self):  # property: numpydoc ignore=RT01
        """Share of the length sensors (``L_*``) in each command."""
        return self.part(LENGTH + "_")

    @property
    def force_part(self):  # property: numpydoc ignore=RT01
        """Share of the force sensors (``F_*``) in each command (0 under the force ablation)."""
        return self.part(FORCE + "_")


class ReflexController:
    """The reflex controller of eq. 10, closing the loop of :func:`reflexlite.simulation.simulate`.

    Parameters
    ----------
    learner : ConnectivityLearner
        A fitted learner; its ``Q_``, noise bounds, derivative scale and (for
        ``q_units="per-sample"``) ``sample_rate_`` are used.
    sample_rate : float or None
        Rate at which the controller is called, in Hz; ``None`` means the
        learner's ``sample_rate_``.
    window : int
        Samples averaged per command, and samples each command is held (the
        thesis: 5).
    use_force : bool
        ``False``: the force ablation, the force sensors' weights set to 0.
    gain : float
        Extra factor on every command (1: eq. 10 as read with ``q_units``;
        the thesis, section 6.1, leaves gains to supraspinal modulation).
    q_units : {"per-sample", "si"}
        Reading of the units of eq. 9 (module docstring): ``"per-sample"``
        multiplies ``Q_`` by the learner's ``sample_rate_``.
    idle_reset : bool
        Return to idle after a window in which no derivative left its band
        (not in the thesis; off by default).
    limit : float or None
        Largest command magnitude sent to the motors (``None``: no limit).
    sensor_names : sequence of str
        Names of the sensor row passed to each call (the simulator's
        channels; default the hip's, ``HIP.sensor_names``); every sensor the
        learner used must be among them.
    motor_names : sequence of str
        Motors the controller drives, in the simulator's order (default
        ``HIP.motor_names``; a model's own are ``model.names.motor_names``).

    Attributes
    ----------
    weights_ : ndarray, shape (M, S)
        The factors of eq. 10 in use, ``gain * units * Q / max|dS/dt|``, per
        second of sensor derivative.
    unit_factor_ : float
        ``learner.sample_rate_`` for ``"per-sample"``, 1 for ``"si"``.
    windows_ : list of ReflexWindow
        Every window completed since the last :meth:`reset`.
    """

    def __init__(self, learner, sample_rate=None, *, window=5, use_force=True, gain=1.0,
                 q_units="per-sample", idle_reset=False, limit=None, sensor_names=HIP.sensor_names,
                 motor_names=HIP.motor_names):
        if not hasattr(learner, "Q_"):
            raise ValueError("learner must be a fitted ConnectivityLearner (call fit first)")
        self.window = check.integer("window", window, minimum=1)
        self.q_units = check.choice("q_units", q_units, Q_UNITS)
        learned_rate = getattr(learner, "sample_rate_", None)
        if sample_rate is None or self.q_units == "per-sample":
            if learned_rate is None:
                raise ValueError("learner has no sample_rate_ (refit it with this version of reflexlite)")
            learned_rate = check.positive("learner.sample_rate_", learned_rate)
        self.sample_rate = learned_rate if sample_rate is None else check.positive("sample_rate", sample_rate)
        self.use_force = bool(use_force)
        self.idle_reset = bool(idle_reset)
        self.limit = None if limit is None else check.positive("limit", limit)
        # a negative gain would silently turn every reflex around
        self.gain = check.positive("gain", gain)
        sensor_names, motor_names = tuple(sensor_names), tuple(motor_names)
        missing = [s for s in learner.sensor_names_ if s not in sensor_names]
        if missing:
            raise ValueError(f"sensor_names lacks the learner's sensor(s) {', '.join(missing)}")
        self._columns = np.array([sensor_names.index(s) for s in learner.sensor_names_], dtype=int)
        rows = []
        for m in motor_names:
            if m not in learner.motor_names_:
                raise ValueError(f"motor_names: the learner has no motor {m!r}")
            rows.append(learner.motor_names_.index(m))
        self.motor_names = motor_names
        self.sensor_names = tuple(learner.sensor_names_)
        self.unit_factor_ = learned_rate if self.q_units == "per-sample" else 1.0
        q = np.asarray(learner.Q_, dtype=float)[rows]
        weights = self.gain * self.unit_factor_ * q / np.asarray(learner.derivative_scale_, dtype=float)
        if not self.use_force:
            weights[:, [j for j, s in enumerate(self.sensor_names) if s.startswith(FORCE + "_")]] = 0.0
        self.weights_ = weights
        self._low = np.asarray(learner.noise_min_, dtype=float)
        self._high = np.asarray(learner.noise_max_, dtype=float)
        self.reset()

    def reset(self):
        """Forget all history: idle, command 0, no windows."""
        self._previous = None
        self._buffer = []
        self._start = None
        self._outside = False
        self._collecting = False
        self.command_ = np.zeros(self.weights_.shape[0])
        self.windows_ = []

    def __call__(self, t, sensors):
        """Next motor command from the sensor row just read (see the module docstring).

        Parameters
        ----------
        t : float
            Time of the sensor row, s.
        sensors : array_like, shape (S_all,)
            The row of every sensor of the simulation (the controller picks its own
            columns).

        Returns
        -------
        ndarray, shape (M,)
            The command to send, one per motor (clipped to ``limit``).
        """
        s = np.asarray(sensors, dtype=float)[self._columns]
        d = np.zeros_like(s) if self._previous is None else (s - self._previous) * self.sample_rate
        self._previous = s
        outside = bool(np.any((d < self._low) | (d > self._high)))
        if not self._collecting:
            if not outside:
                return self._sent()
            self._collecting = True
        if not self._buffer:
            self._start = float(t)
        self._buffer.append(d)
        self._outside |= outside
        if len(self._buffer) == self.window:
            mean = np.mean(self._buffer, axis=0)
            idle = self.idle_reset and not self._outside
            parts = np.zeros_like(self.weights_) if idle else self.weights_ * mean
            self.windows_.append(ReflexWindow(self._start, float(t), mean, parts, self._outside,
                                              self.motor_names, self.sensor_names))
            self.command_ = parts.sum(axis=1)
            self._collecting = not idle
            self._buffer, self._outside = [], False
        return self._sent()

    def _sent(self):
        """The command as sent: eq. 10's, clipped to the limit."""
        if self.limit is None:
            return self.command_.copy()
        return np.clip(self.command_, -self.limit, self.limit)
