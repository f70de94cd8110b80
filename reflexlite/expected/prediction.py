"""The predicted sign table of Q: what a body's own mechanics say the learner will find.

:func:`predict` runs, for every muscle ``i`` of every limb, either the exact
linear response to a 1 N tension pulse (:mod:`~reflexlite.expected.linear`,
the default) or the twitch itself through the nonlinear limb and muscle laws
(:mod:`~reflexlite.expected.twitch`, with ``amplitude``), reads the change
of every sensor ``j`` of the same limb over the learner's window, and turns
it into the sign of ``Q(M_i -> S_j)``: the opposite of the change (eq. 9's
minus sign). Sensors of another limb are 0: the limbs are independent.

Margins. A length entry whose change is below ``margin`` times the largest
length change for the same pulse is "either" (any learned sign, or none, is
accepted); a force entry below ``force_floor`` times the largest force change
is 0 (no connection expected), and between ``force_floor`` and ``margin``
"either".
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .. import _validate as check
from ..bodies import make_body
from ..channels import Channels
from ..model import BodyModel
from ..muscles import MUSCLE_MODELS, muscle_params
from .linear import linearize, pulse_response
from .table import ExpectedTable
from .twitch import twitch_readings

# Every bad input raises ValueError, even a wrong type (the package's convention).
# ruff: noqa: TRY004


@dataclass(frozen=True)
class Prediction:
    """The predicted signs of Q for a body and a muscle model.

    Attributes
    ----------
    motor_names, sensor_names : tuple of str
        ``M_X`` for every leg muscle X; ``F_X`` then ``L_X``.
    response : ndarray, shape (motors, sensors)
        Predicted sensor change over the learner's window (N, m): per 1 N
        pulse, or for the simulated twitch.
    signs : ndarray of int, shape (motors, sensors)
        Predicted sign of Q: ``-sign(response)``, 0 where no connection is expected.
    either : ndarray of bool, shape (motors, sensors)
        Entries too small to predict: any learned sign (or none) is accepted.
    short_pulse : ndarray of int, shape (motors, sensors)
        Same-limb length entries: ``sign(r_j^T M^-1 r_i)``, the short-pulse
        limit of the linear response; 0 elsewhere (and everywhere when the
        prediction comes from simulated twitches).
    same_limb : ndarray of bool, shape (motors, sensors)
        Entries whose motor and sensor belong to one limb.
    settings : dict
        ``duration``, ``lag``, ``sample_rate``, ``margin``, ``force_floor``,
        ``amplitude``, ``muscle``.
    names : Channels
        The body's channel names.
    """

    motor_names: tuple
    sensor_names: tuple
    response: np.ndarray
    signs: np.ndarray
    either: np.ndarray
    short_pulse: np.ndarray
    same_limb: np.ndarray
    settings: dict
    names: Channels

    #: What the table is based on (an :class:`~reflexlite.expected.table.ExpectedTable`'s ``basis``).
    basis = "prediction"

    def expected(self):
        """The predicted signs and "either" entries as an :class:`~reflexlite.expected.table.ExpectedTable`.

        Returns
        -------
        ExpectedTable
            With ``basis="prediction"``.
        """
        return ExpectedTable(self.motor_names, self.sensor_names, self.signs, self.either, self.names,
                             "prediction")

    def check(self, learned, motor_names=None, sensor_names=None):
        """Compare a fitted learner (or a learned Q with its names) with the prediction.

        :meth:`ExpectedTable.check <reflexlite.expected.table.ExpectedTable.check>`
        of :meth:`expected`: "either" entries are not counted.

        Parameters
        ----------
        learned : ConnectivityLearner or array_like, shape (M, S)
            A fitted learner, or a learned ``Q`` with ``motor_names`` and ``sensor_names``.
        motor_names, sensor_names : sequence of str, optional
            The rows and columns of a matrix ``learned``.

        Returns
        -------
        ConnectivityCheck
        """
        return self.expected().check(learned, motor_names, sensor_names)

    def length_columns(self):
        """Indices of the ``L_`` sensors.

        Returns
        -------
        list of int
            Column indices of the length sensors in ``sensor_names``.
        """
        return [j for j, s in enumerate(self.sensor_names) if s.startswith("L_")]

    def short_pulse_differences(self, *, count_either=True):
        """Same-limb length entries where the short-pulse sign differs from the predicted one.

        All limbs together.

        Parameters
        ----------
        count_either : bool
            Count "either" entries too.

        Returns
        -------
        int
            The number of such entries.
        """
        cols = self.length_columns()
        diff = (self.short_pulse[:, cols] != self.signs[:, cols]) & self.same_limb[:, cols]
        if not count_either:
            diff &= ~self.either[:, cols]
        return int(diff.sum())

    def compare(self, learned):
        """Count disagreements of a learned Q (or its signs) with the prediction, outside "either".

        The counts of :meth:`check` as a small dict (for JSON).

        Parameters
        ----------
        learned : array_like, shape (motors, sensors)
            A learned connectivity matrix Q, or its signs; finite.

        Returns
        -------
        dict
            ``wrong_signs`` (opposite sign), ``missing`` (predicted a sign, learned 0),
            ``false`` (predicted 0, learned a sign) and ``correct`` (all three zero).

        Raises
        ------
        ValueError
            If ``learned`` is not a finite 2-D array of the prediction's shape.
        """
        c = self.check(learned, self.motor_names, self.sensor_names)
        return {"wrong_signs": c.wrong_signs, "missing": c.missing_connections, "false": c.false_connections,
                "correct": c.correct}

    def table(self, which="signs"):
        """The predicted signs (``+``, ``-``, ``0``, ``?`` for either) or short-pulse signs as text.

        Parameters
        ----------
        which : {"signs", "short_pulse"}
            ``"signs"``: the predicted signs (:meth:`ExpectedTable.text
            <reflexlite.expected.table.ExpectedTable.text>`); anything else:
            the short-pulse signs.

        Returns
        -------
        str
            One line per motor, one column per sensor, with a header line.
        """
        if which == "signs":
            return self.expected().text()
        no_either = np.zeros(self.short_pulse.shape, dtype=bool)
        return ExpectedTable(self.motor_names, self.sensor_names, self.short_pulse, no_either, self.names,
                             "prediction").text()


def learner_window(duration, lag=1, sample_rate=20.0):
    """The interval ``(a, b)`` (s after the twitch starts) over which eq. 9 sums a sensor's change.

    For a twitch of ``N = duration * sample_rate`` samples starting at sample
    ``k0``, eq. 9 at lag ``l`` sums the backward differences of samples
    ``k0 + l .. k0 + l + N - 1``: the change from ``(l - 1) / sample_rate`` to
    ``duration + (l - 1) / sample_rate`` (from 0 for ``l = 0``: nothing moves
    before the twitch).

    Parameters
    ----------
    duration : float
        Twitch duration in s.
    lag : int, default 1
        Eq. 7's lag in samples, ``>= 0``.
    sample_rate : float, default 20.0
        Sample rate in Hz.

    Returns
    -------
    tuple of float
        ``(a, b)`` in s after the twitch starts.

    Raises
    ------
    ValueError
        If ``duration`` or ``sample_rate`` is not positive, or ``lag`` not a
        non-negative integer.
    """
    shift = (check.integer("lag", lag, minimum=0) - 1) / check.positive("sample_rate", sample_rate)
    return max(0.0, shift), check.positive("duration", duration) + shift


def _active(t, duration):
    # the twitch's command as a sample at t reads it: applied on (0, duration]
    return 1.0 if 0.0 < t <= duration else 0.0


def _linear_changes(model, side, windows, duration):
    # per muscle i: the length and force changes (windows x muscles) over each window
    lin = linearize(model, side)
    m = len(model.body.limb(side).muscle_names)
    g = lin.grad[:m]
    times = np.ravel(windows)
    short = np.sign(g @ np.linalg.inv(lin.M) @ g.T).astype(int)  # [j, i] = sign(r_j M^-1 r_i)
    pulse = np.array([_active(b, duration) - _active(a, duration) for a, b in windows])
    out = []
    for i in range(m):
        dq, ddq = pulse_response(lin, -g[i], duration, times)
        dl = (dq[1::2] - dq[0::2]) @ g.T
        dF = lin.stiffness[:m] * dl + lin.damping[:m] * ((ddq[1::2] - ddq[0::2]) @ g.T)
        dF[:, i] += pulse  # the 1 N pulse, as the sensor reads it
        out.append((dl, dF))
    return out, short.T


def _twitch_changes(model, side, windows, duration, amplitude, sample_rate):
    limb = model.body.limb(side)
    m = len(limb.muscle_names)
    out = []
    for name in limb.muscle_names:
        lengths, forces = twitch_readings(model, side + name, amplitude, duration, np.ravel(windows),
                                          sample_rate)
        out.append(((lengths[:, 1::2] - lengths[:, 0::2]).T, (forces[:, 1::2] - forces[:, 0::2]).T))
    return out, np.zeros((m, m), dtype=int)


def _record(muscle, name):
    # a muscle model's parameter record from its name or the record itself
    if isinstance(muscle, str):
        return muscle_params(muscle)
    if not isinstance(muscle, tuple(MUSCLE_MODELS.values())):
        kinds = ", ".join(MUSCLE_MODELS)
        raise ValueError(f"{name} must be a muscle-model name ({kinds}) or parameter record, got {muscle!r}")
    return muscle


def _lags(lag, shape):
    arr = np.asarray(lag)
    if arr.ndim == 0:
        return np.full(shape, check.integer("lag", lag, minimum=0), dtype=int)
    if arr.shape != shape or not np.issubdtype(arr.dtype, np.integer) or np.any(arr < 0):
        raise ValueError(f"lag must be a non-negative integer or an integer array of shape {shape} "
                         f"(the learner's best_lag_), got {arr.dtype} of shape {arr.shape}")
    return arr.astype(int)


def predict(body, muscle="hill", external=None, *, duration=0.5, lag=1, sample_rate=20.0,
            margin=0.1, force_floor=0.01, amplitude=None):
    """The predicted sign table of Q for a body and a muscle model.

    Parameters
    ----------
    body : str, BodyParams or PlanarBody
        The body (:func:`~reflexlite.bodies.make_body`: ``"leg"``, the hip's
        parameters, any planar body).
    muscle : str or parameter record
        Leg-muscle model: a name of :data:`reflexlite.muscles.MUSCLE_MODELS`
        or its parameter record.
    external : str or parameter record, optional
        Model of the external muscles (their passive stiffness); default ``HillParams()``.
    duration : float
        Twitch duration in s (the protocol's ``smt_duration``).
    lag : int or ndarray of int, shape (motors, sensors)
        Eq. 7's lag (samples) whose window eq. 9 sums (:func:`learner_window`):
        one for all entries (default 1, the twitch itself), or per entry (a
        fitted learner's ``best_lag_``: the prediction of exactly what it summed).
    sample_rate : float
        Hz.
    margin, force_floor : float
        Relative thresholds for "either" and for no connection (module docstring).
    amplitude : float, optional
        ``None``: the linear response to a 1 N pulse (the body alone). A
        number: the twitch at this activation through the muscle laws,
        simulated (:func:`~reflexlite.expected.twitch.twitch_readings`;
        ``duration`` then a whole number of samples).

    Returns
    -------
    Prediction
    """
    body = make_body(body)
    duration = check.positive("duration", duration)
    sample_rate = check.positive("sample_rate", sample_rate)
    margin = check.in_range("margin", margin, 0.0, 1.0)
    force_floor = check.in_range("force_floor", force_floor, 0.0, margin)
    if amplitude is not None:
        amplitude = check.positive("amplitude", amplitude)
    params = _record(muscle, "muscle")
    model = BodyModel(body, params, None if external is None else _record(external, "external"))
    actuators = body.leg_actuators()
    n_act = len(actuators)
    shape = (n_act, 2 * n_act)
    lags = _lags(lag, shape)
    used = sorted({int(x) for x in lags.flat})
    windows = [learner_window(duration, x, sample_rate) for x in used]
    pick = np.searchsorted(used, lags)  # window index of every entry
    response, signs = np.zeros(shape), np.zeros(shape, dtype=int)
    either, same, short = np.zeros(shape, dtype=bool), np.zeros(shape, dtype=bool), np.zeros(shape, dtype=int)
    start = 0
    for side, limb in body.limbs:
        if amplitude is None:
            changes, limb_short = _linear_changes(model, side, windows, duration)
        else:
            changes, limb_short = _twitch_changes(model, side, windows, duration, amplitude, sample_rate)
        m = len(limb.muscle_names)
        f_cols, l_cols = slice(start, start + m), slice(n_act + start, n_act + start + m)
        for i, (dl_all, dF_all) in enumerate(changes):
            row, k = start + i, np.arange(m)
            dl, dF = dl_all[pick[row, l_cols], k], dF_all[pick[row, f_cols], k]
            same[row, f_cols] = same[row, l_cols] = True
            response[row, f_cols], response[row, l_cols] = dF, dl
            signs[row, l_cols] = -np.sign(dl)
            either[row, l_cols] = np.abs(dl) < margin * np.max(np.abs(dl))
            firm = np.abs(dF) >= force_floor * np.max(np.abs(dF))
            signs[row, f_cols] = np.where(firm, -np.sign(dF), 0)
            either[row, f_cols] = firm & (np.abs(dF) < margin * np.max(np.abs(dF)))
            short[row, l_cols] = limb_short[i]
        start += m
    settings = {"duration": duration, "lag": lag if np.ndim(lag) == 0 else "per entry",
                "sample_rate": sample_rate, "margin": margin, "force_floor": force_floor,
                "amplitude": amplitude, "muscle": getattr(params, "name", type(params).__name__)}
    names = model.names
    return Prediction(names.motor_names, names.sensor_names, response, signs, either, short, same, settings,
                      names)


def stretch_response(body, muscle="hill", external=None, *, duration=0.5):
    """Length change of every leg muscle over a 1 N pulse of each external muscle, from rest (linear).

    Parameters
    ----------
    body : str, BodyParams or PlanarBody
        The body whose limbs are pulsed (:func:`~reflexlite.bodies.make_body`).
    muscle : str or parameter record, default "hill"
        Leg-muscle model: a name of :data:`reflexlite.muscles.MUSCLE_MODELS`
        or its parameter record.
    external : str or parameter record, optional
        Model of the external muscles; default ``HillParams()``.
    duration : float, default 0.5
        Pulse duration in s; the length change is read at its end.

    Returns
    -------
    dict
        ``{side: {external: {muscle: dl}}}`` in m.

    Raises
    ------
    ValueError
        If ``body`` is no body, or a limb has no stable rest posture.
    """
    body = make_body(body)
    external = None if external is None else _record(external, "external")
    model = BodyModel(body, _record(muscle, "muscle"), external)
    out = {}
    for side, limb in body.limbs:
        lin = linearize(model, side)
        m = len(limb.muscle_names)
        table = {}
        for k, ext in enumerate(limb.external_names):
            dq, _ = pulse_response(lin, -lin.grad[m + k], duration, [duration])
            table[ext] = dict(zip(limb.muscle_names, (lin.grad[:m] @ dq[0]).tolist()))
        out[side] = table
    return out
