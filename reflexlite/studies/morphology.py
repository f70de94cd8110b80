"""A change of morphology part-way through the twitching, and how fast the learner follows it.

The thesis's claim is that the reflexes a body learns reflect its mechanics.
If so, when the mechanics change (an attachment point moves, a segment
gets heavier, a moment arm shrinks) and the body keeps twitching, the
learned table should come to match the *new* body's prediction
(``reflexlite.expected.predict``). This module measures after how
many twitches it does.

How the two bodies are joined. The run is two simulations: the body before
the change from rest (noise phase, settle, ``cycles_before`` cycles of
twitches), then the body after the change from the *state the first run
ended in* (joint angles and speeds, and the muscles' own states such as an
ECCEROBOT spool; :func:`join_runs` requires the two models' state layouts
to be equal, which holds for any change of geometry or mass that keeps the
limbs' joints and muscles). The change happens at the end of a wait, with
the legs nearly at rest; the new body then settles into its own rest
posture during ``settle_after`` s before its first twitch. Each muscle of the
new body is bound to *its* hanging length (:class:`reflexlite.model.body_model.BodyModel`
binds every law that way): a moved attachment comes with a muscle whose
rest length fits it, as a transferred tendon is tensioned by the surgeon.
The lengths a sensor reads jump at the change (the path is another one);
that jump falls between two samples where no motor is active, so neither
rule reads it as a connection.

Twitch order. Every cycle twitches each leg muscle once, in an order drawn
from a seeded :class:`numpy.random.Generator`
(:func:`~reflexlite.protocol.learning_stage.twitch_order`), so a window of one
cycle holds every muscle; :func:`~reflexlite.protocol.learning_stage.cycled_schedule`
builds the schedule (the protocol's noise phase, then the twitch slots).

Two rules:

- *thesis, sliding window*: eqs. 6-9 refitted after every twitch on the
  rest phase plus the slots of the last ``window`` twitches of every muscle
  (:func:`window_start`): a muscle's row forgets the old body once it has
  twitched ``window`` times since the change;
- *hebbian* (:mod:`reflexlite.learning.hebbian`): the online rule run over the
  whole recording, read after every twitch; it forgets at the rate its
  decay term sets (``tau`` s of full activity per muscle).

What "matches" means: the learned **length** signs (the entries geometry
decides; a Hill muscle's force entries do not depend on it) against the
new body's prediction, outside its "either" entries: no opposite sign and
no missing connection (:func:`length_disagreements`). The number of
twitches to match is counted from the change to the first twitch after
which the table matches and keeps matching to the end of the run (``None``
if it never settles).
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass, field

import numpy as np

from .. import _validate as check
from ..expected import predict
from ..learning import HebbianRule
from ..learning.learner import ConnectivityLearner
from ..model import BodyModel
from ..protocol import ProtocolParams, cycled_schedule, twitch_order, twitch_slots
from ..recording.record import Recording
from ..simulation.simulate import simulate

# Every bad input raises ValueError, even a wrong type (the package's convention).
# ruff: noqa: TRY004


def _final_state(model, rec):
    names = model.state_names
    return np.array([rec.channel(n)[-1] for n in names])


def join_runs(before, after, first, second, sample_rate=20.0):
    """Simulate ``first`` on model ``before``, then ``second`` on ``after`` from the state it ended in.

    Parameters
    ----------
    before, after : BodyModel
        The body before and after the change; their state layouts must agree.
    first, second : Schedule
        Their durations must be whole numbers of samples.
    sample_rate : float

    Returns
    -------
    Recording
        The body's channels over both runs (``second``'s times shifted by
        ``first.duration``; its first sample, the joint, dropped: it repeats
        the last of ``first``).
    """
    for name, model in (("before", before), ("after", after)):
        if not isinstance(model, BodyModel):
            raise ValueError(f"{name} must be a BodyModel, got {type(model).__name__}")
    if before.state_names != after.state_names or before.names != after.names:
        raise ValueError("before and after must have the same channels and state layout "
                         f"({before.n_states} and {after.n_states} states)")
    for name, s in (("first", first), ("second", second)):
        n = s.duration * sample_rate
        if abs(n - round(n)) > 1e-9:
            raise ValueError(f"{name}'s duration {s.duration} s is not a whole number of samples "
                             f"at {sample_rate} Hz")
    extra = ("kinematics", "actuator")
    one = simulate(before, first, sample_rate=sample_rate, extra=extra)
    two = simulate(after, second, sample_rate=sample_rate, extra=extra,
                   initial_state=_final_state(before, one))
    sensors = list(before.names.sensor_names)
    one, two = one.select(sensors=sensors), two.select(sensors=sensors)
    meta = {"generator": "reflexlite.studies.morphology.join_runs", "model": before.describe(),
            "changed_model": after.describe(), "change_time": first.duration, "sample_rate": sample_rate}
    return Recording(np.concatenate([one.time, two.time[1:] + first.duration]),
                     np.vstack([one.motor, two.motor[1:]]), np.vstack([one.sensor, two.sensor[1:]]),
                     one.motor_names, one.sensor_names, meta, units=dict(one.units))


def _concatenate(a, b):
    """Two recordings of the same channels one after the other (times kept)."""
    return Recording(np.concatenate([a.time, b.time]), np.vstack([a.motor, b.motor]),
                     np.vstack([a.sensor, b.sensor]), a.motor_names, a.sensor_names, dict(a.metadata),
                     units=dict(a.units))


def length_disagreements(prediction, learned):
    """Opposite and missing length signs of a learned Q against a prediction (outside "either").

    Parameters
    ----------
    prediction : Prediction
        ``reflexlite.expected.predict`` of the body.
    learned : array_like, shape (motors, sensors)
        A learned Q (or its signs).

    Returns
    -------
    dict
        ``wrong_signs``, ``missing``, ``false`` (as ``reflexlite.expected.Prediction.compare``)
        counted over the ``L_`` columns only, and ``correct``.
    """
    learned = np.array(learned, dtype=float)
    cols = np.zeros(learned.shape[1], dtype=bool)
    cols[prediction.length_columns()] = True
    return prediction.compare(np.where(cols[None, :], learned, prediction.signs))


@dataclass(frozen=True)
class MorphologyChange:
    """What :func:`morphology_change` measured.

    Attributes
    ----------
    twitch_times : ndarray, shape (n,)
        Start (s) of every twitch after the change.
    disagreements : dict of str to ndarray of int, shape (n,)
        Per rule: wrong plus missing length signs against the new body's
        prediction after each of those twitches.
    old_disagreements : dict of str to ndarray of int, shape (n,)
        The same against the old body's prediction.
    twitches_to_match : dict of str to int or None
        Per rule: twitches after the change until the table matches for good.
    entries_changed : int
        Firm length entries whose predicted sign differs between the two bodies.
    change_time : float
        s.
    settings : dict
    """

    twitch_times: np.ndarray
    disagreements: dict
    old_disagreements: dict
    twitches_to_match: dict
    entries_changed: int
    change_time: float
    settings: dict = field(default_factory=dict)


def window_start(twitched, window):
    """Index of the first twitch of the sliding window ending at the last of ``twitched``.

    The window holds the last ``window`` twitches of every muscle twitched so
    far (fewer for a muscle twitched fewer times): it reaches back to the
    earliest of them.

    Parameters
    ----------
    twitched : sequence of str
        The muscles twitched so far, in order.
    window : int
        Twitches of every muscle in the window.

    Returns
    -------
    int
    """
    seen, start = {}, len(twitched) - 1
    for k in range(len(twitched) - 1, -1, -1):
        m = twitched[k]
        if seen.get(m, 0) < window:
            seen[m] = seen.get(m, 0) + 1
            start = k
    return start


def settled_after(bad):
    """The number of twitches after which ``bad`` stays 0 to the end.

    Parameters
    ----------
    bad : array_like of int
        Disagreements after each twitch.

    Returns
    -------
    int or None
        1 + the index from which every entry is 0; ``None`` if the last is not 0.
    """
    bad = np.asarray(bad)
    if bad.size == 0 or bad[-1] != 0:
        return None
    nonzero = np.flatnonzero(bad != 0)
    return int(nonzero[-1] + 2) if nonzero.size else 1


def _count(p, q):
    d = length_disagreements(p, q)
    return d["wrong_signs"] + d["missing"]


def morphology_change(before, after, *, cycles_before=2, cycles_after=4, window=1, seed=0,
                      params=None, settle_after=20.0, tau=1.0):
    """Twitch a body, change it, keep twitching: how many twitches until the learned table fits the new body.

    Parameters
    ----------
    before, after : BodyModel
        Same channels and state layout (for example one body with a moved
        attachment point or a heavier segment).
    cycles_before, cycles_after : int
        Cycles of twitches (each muscle once per cycle) before and after the change.
    window : int
        The thesis rule's sliding window: the last ``window`` twitches of
        every muscle (:func:`window_start`).
    seed : int
        Seed of the noise, the twitch order and the Hebbian rule's initial weights.
    params : ProtocolParams, optional
        Twitch, wait and noise settings.
    settle_after : float
        Rest (s) of the new body before its first twitch.
    tau : float
        The Hebbian rule's time constant (s of full activity).

    Returns
    -------
    MorphologyChange
    """
    p = ProtocolParams() if params is None else params
    if not isinstance(p, ProtocolParams):
        raise ValueError(f"params must be a ProtocolParams, got {type(p).__name__}")
    for name, model in (("before", before), ("after", after)):
        if not isinstance(model, BodyModel):
            raise ValueError(f"{name} must be a BodyModel, got {type(model).__name__}")
    window = check.integer("window", window, minimum=1)
    cycles_before = check.integer("cycles_before", cycles_before, minimum=1)
    cycles_after = check.integer("cycles_after", cycles_after, minimum=1)
    settle_after = check.non_negative("settle_after", settle_after)
    plan = cycled_schedule(before.names, cycles_before, seed, p)
    first, rest_until, before_order = plan.schedule, plan.rest_until, [m for _, m in plan.twitches]
    rng = np.random.default_rng(np.random.SeedSequence([check.integer("seed", seed, minimum=0), 1]))
    order = twitch_order(before.names.leg, cycles_after, rng)
    second = twitch_slots(before.names, order, p, lead=settle_after)
    rec = join_runs(before, after, first, second)
    change = first.duration
    starts = change + settle_after + p.slot_duration * np.arange(len(order))
    ends = starts + p.slot_duration - 1.0 / rec.sample_rate  # the slot's last sample

    kw = {"muscle": after.muscle, "external": after.external, "duration": p.smt_duration}
    new, old = predict(after.body, **kw), predict(before.body, **kw)
    firm = ~(new.either | old.either)
    firm[:, [j for j in range(firm.shape[1]) if j not in new.length_columns()]] = False
    changed = int(np.sum(firm & (new.signs != old.signs)))

    every = before_order + order  # every twitch of the run, in order
    all_starts = np.concatenate([rest_until + p.settle_time + p.slot_duration * np.arange(len(before_order)),
                                 starts])
    rest = rec.time_slice(stop=rest_until)
    thesis, thesis_old = [], []
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)  # motors outside the window
        for k in range(len(order)):
            last = len(before_order) + k
            lo = all_starts[window_start(every[: last + 1], window)] - 1.0
            part = rec.time_slice(start=lo, stop=ends[k] + 0.5 / rec.sample_rate)
            q = ConnectivityLearner().fit(_concatenate(rest, part), rest_until=rest_until).Q_
            thesis.append(_count(new, q))
            thesis_old.append(_count(old, q))
        heb = ConnectivityLearner(rule=HebbianRule(tau=tau, seed=seed, record_every=0.5)).fit(rec, rest_until)
    at = np.searchsorted(heb.history_time_, ends, side="right") - 1
    thr = heb.checked_params()[1]
    # history_Q_ is -W / m_i(t) unthresholded; the rule keeps |W| > threshold, |W| = |Q| m_i(t)
    m_scale = np.maximum.accumulate(np.abs(rec.motor), axis=0)
    hebbian, hebbian_old = [], []
    for i in at:
        q = heb.history_Q_[i]
        scale = m_scale[np.searchsorted(rec.time, heb.history_time_[i], side="right") - 1]
        q = np.where(np.abs(q) * scale[:, None] > thr, q, 0.0)
        hebbian.append(_count(new, q))
        hebbian_old.append(_count(old, q))
    bad = {"thesis": np.array(thesis), "hebbian": np.array(hebbian)}
    bad_old = {"thesis": np.array(thesis_old), "hebbian": np.array(hebbian_old)}
    settings = {"cycles_before": cycles_before, "cycles_after": cycles_after, "window": window, "seed": seed,
                "settle_after": settle_after, "tau": tau, "hebbian_threshold": thr}
    return MorphologyChange(starts, bad, bad_old, {r: settled_after(b) for r, b in bad.items()}, changed,
                            change, settings)
