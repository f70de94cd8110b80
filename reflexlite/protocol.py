"""The learning-stage protocol: noise collection, single muscle twitches, perturbations.

:func:`learning_schedule` turns :class:`ProtocolParams` and a seed into a
:class:`~reflexlite.simulation.schedule.Schedule` the simulator runs, plus a
:class:`ProtocolPlan` that says what happened when.

The learning stage (thesis section 4.4):

1. *Noise collection* (``noise_duration``, 20 s): every leg muscle contracts
   very slightly and at random. Every ``noise_step`` seconds each leg muscle's
   activation is redrawn uniformly from ``[0, noise_magnitude]`` (default a
   tenth of the twitch amplitude). The learner takes its noise bounds from
   this phase. The thesis gives no noise process, only that magnitudes from
   a tenth to a half of the twitch made "no significant effect"; the default
   step, 1 s, was chosen by measurement (the book's Experiment 1 page): with
   it the learned connectivity is the same for every magnitude in that range.
   Steps of 0.5 s, about half the legs' swing period, pump the swing and
   widen the noise bands until a half-twitch noise loses connections and the
   reflex test's stretch no longer leaves the length band.
2. *Settling* (``settle``, default ``smt_wait``): all muscles rest, so that
   the first twitch does not start on top of the noise phase's after-effects
   (the legs still swing, and unpowered ECCEROBOT spools creep back).
3. *Twitches*: ``n_smt`` slots of ``smt_duration + smt_wait`` seconds. At the
   start of each slot one leg muscle, drawn uniformly, contracts with constant
   activation ``smt_amplitude`` for ``smt_duration``; then all muscles rest for
   ``smt_wait``, long enough for the legs to stop swinging.

Perturbations (Experiment 2). The thesis perturbs "during the learning stage
(i.e. during the SMTs)" with "short contractions with constant intensity
(half the magnitude of the SMT)" of the external muscles, with a given
probability; it says no more. The rule, exactly: every twitch slot (a twitch
and its wait) is a *perturbation slot*. In each, independently, with
probability ``perturbation_probability``, one external muscle drawn uniformly
from the four contracts with activation ``perturbation_amplitude`` (default
half the twitch amplitude) for ``perturbation_duration`` (default the twitch
duration). Where it starts is ``perturbation_placement``:

- ``"slot"`` (default): uniformly anywhere in the slot such that it ends
  within it, ``[t_twitch, t_twitch + smt_duration + smt_wait - duration]``:
  most perturbations then fall in the wait, after the twitch;
- ``"overlap"`` (the worst case): uniformly in ``[t_twitch - duration,
  t_twitch + smt_duration]``, so that it overlaps its twitch by anything
  from nothing to all of it.

``perturb_noise_phase=True`` makes the noise phase a perturbation slot as
well (start uniform in the phase), where a perturbation widens the noise
bounds; the thesis does not perturb there. Its draw is made whether or not
it is used, so the twitch slots' perturbations are the same either way.

Randomness: three independent streams are spawned from the seed (twitch
muscles, noise levels, perturbations), so that the same seed gives the same
twitches whatever the perturbation probability.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from . import _validate as check
from .bodies.hip import HIP
from .channels import Channels
from .simulation.schedule import Schedule

#: Where a perturbation may start in its slot (see the module docstring).
PLACEMENTS = ("slot", "overlap")


@dataclass(frozen=True)
class ProtocolParams:  # dataclass fields: numpydoc ignore=PR02
    """Parameters of the learning stage (an immutable, validated record).

    Parameters
    ----------
    noise_duration : float
        Length of the noise-collection phase in s.
    noise_magnitude : float or None
        Upper bound of the noise activations; ``None`` means ``smt_amplitude / 10``.
    noise_step : float
        Time between redraws of the noise activations, in s.
    settle : float or None
        Rest between the noise phase and the first twitch, in s; ``None``
        means ``smt_wait``.
    n_smt : int
        Number of single muscle twitches.
    smt_amplitude : float
        Activation of a twitch.
    smt_duration : float
        Length of a twitch in s.
    smt_wait : float
        Rest after each twitch in s.
    perturbation_probability : float
        Probability of a perturbation per slot (Experiment 2's ``p``).
    perturbation_amplitude : float or None
        Activation of a perturbation; ``None`` means ``smt_amplitude / 2``.
    perturbation_duration : float or None
        Length of a perturbation in s; ``None`` means ``smt_duration``.
    perturbation_placement : {"slot", "overlap"}
        Where in its slot a perturbation starts: anywhere such that it ends
        within the slot, or overlapping its twitch. The module docstring has
        the details.
    perturb_noise_phase : bool
        Also perturb the noise-collection phase (not in the thesis).
    """

    noise_duration: float = 20.0
    noise_magnitude: float | None = None
    noise_step: float = 1.0
    settle: float | None = None
    n_smt: int = 30
    smt_amplitude: float = 2.0
    smt_duration: float = 0.5
    smt_wait: float = 20.0
    perturbation_probability: float = 0.0
    perturbation_amplitude: float | None = None
    perturbation_duration: float | None = None
    perturbation_placement: str = "slot"
    perturb_noise_phase: bool = False

    def __post_init__(self):
        set_ = object.__setattr__
        set_(self, "noise_duration", check.positive("noise_duration", self.noise_duration))
        if self.noise_magnitude is not None:
            set_(self, "noise_magnitude", check.non_negative("noise_magnitude", self.noise_magnitude))
        set_(self, "noise_step", check.positive("noise_step", self.noise_step))
        if self.settle is not None:
            set_(self, "settle", check.non_negative("settle", self.settle))
        set_(self, "n_smt", check.integer("n_smt", self.n_smt, minimum=1))
        set_(self, "smt_amplitude", check.positive("smt_amplitude", self.smt_amplitude))
        set_(self, "smt_duration", check.positive("smt_duration", self.smt_duration))
        set_(self, "smt_wait", check.positive("smt_wait", self.smt_wait))
        set_(self, "perturbation_probability",
             check.in_range("perturbation_probability", self.perturbation_probability, 0.0, 1.0))
        if self.perturbation_amplitude is not None:
            set_(self, "perturbation_amplitude",
                 check.non_negative("perturbation_amplitude", self.perturbation_amplitude))
        if self.perturbation_duration is not None:
            set_(self, "perturbation_duration",
                 check.positive("perturbation_duration", self.perturbation_duration))
        check.choice("perturbation_placement", self.perturbation_placement, PLACEMENTS)
        set_(self, "perturb_noise_phase", bool(self.perturb_noise_phase))
        room = min(self.noise_duration, self.smt_wait) if self.perturb_noise_phase else self.smt_wait
        if self.perturbation_probability > 0 and self.perturbation_length > room:
            where = f"the noise phase ({self.noise_duration} s) and " if self.perturb_noise_phase else ""
            raise ValueError(
                f"perturbation_duration {self.perturbation_length} s must fit in {where}"
                f"a wait ({self.smt_wait} s)"
            )
        if self.noise_duration < self.noise_step:
            raise ValueError(
                f"noise_duration {self.noise_duration} s must hold at least one noise step of "
                f"{self.noise_step} s"
            )

    def resolved(self):
        """The same protocol with every derived default filled in (``noise_magnitude``, ``settle`` ...).

        The one place the ``None`` defaults are derived is the properties
        below; this record holds their values explicitly, and runs exactly
        the same schedule.

        Returns
        -------
        ProtocolParams
        """
        return replace(self, noise_magnitude=self.noise_level, perturbation_amplitude=self.perturbation_level,
                       perturbation_duration=self.perturbation_length, settle=self.settle_time)

    # Defaults resolved on use, so dataclasses.replace(params, smt_amplitude=...) stays consistent.
    @property
    def noise_level(self):  # property: numpydoc ignore=RT01
        """Upper bound of the noise activations."""
        return self.smt_amplitude / 10 if self.noise_magnitude is None else self.noise_magnitude

    @property
    def perturbation_level(self):  # property: numpydoc ignore=RT01
        """Activation of a perturbation."""
        return self.smt_amplitude / 2 if self.perturbation_amplitude is None else self.perturbation_amplitude

    @property
    def perturbation_length(self):  # property: numpydoc ignore=RT01
        """Length of a perturbation in s."""
        return self.smt_duration if self.perturbation_duration is None else self.perturbation_duration

    @property
    def settle_time(self):  # property: numpydoc ignore=RT01
        """Rest between the noise phase and the first twitch, in s."""
        return self.smt_wait if self.settle is None else self.settle

    @property
    def slot_duration(self):  # property: numpydoc ignore=RT01
        """Length of one twitch slot (twitch plus wait) in s."""
        return self.smt_duration + self.smt_wait

    @property
    def duration(self):  # property: numpydoc ignore=RT01
        """Total length of the learning stage in s."""
        return self.noise_duration + self.settle_time + self.n_smt * self.slot_duration


@dataclass(frozen=True)
class ProtocolPlan:
    """What the protocol does and when: the schedule plus a readable log.

    Attributes
    ----------
    schedule : Schedule
        Activations of all eight muscles.
    rest_until : float
        End of the noise-collection phase in s (the learner's ``rest_until``).
    twitches : tuple of (float, str)
        Start time and leg muscle of every twitch.
    perturbations : tuple of (float, str)
        Start time and external muscle of every perturbation.
    """

    schedule: Schedule
    rest_until: float
    twitches: tuple
    perturbations: tuple


def learning_schedule(params=None, seed=0, *, names=HIP):
    """Build the learning stage's schedule.

    Parameters
    ----------
    params : ProtocolParams, optional
        Defaults to ``ProtocolParams()`` (Experiment 1: 20 s noise, 20 s rest,
        30 twitches of activation 2 lasting 0.5 s, 20 s apart; 655 s in all).
    seed : int or numpy.random.SeedSequence
        Seed of all random draws.
    names : Channels
        The body's channel names (``model.names``; default the hip's): the
        twitches and the noise are drawn among its leg muscles, the
        perturbations among its external muscles, and the schedule's columns
        are its ``actuators``. The hip's draws are those of every earlier
        version.

    Returns
    -------
    ProtocolPlan
    """
    p = ProtocolParams() if params is None else params
    if not isinstance(p, ProtocolParams):
        raise ValueError(f"params must be a ProtocolParams, got {type(p).__name__}")
    if not isinstance(names, Channels):
        raise ValueError(f"names must be a Channels record (model.names), got {type(names).__name__}")
    seq = seed if isinstance(seed, np.random.SeedSequence) else np.random.SeedSequence(_seed(seed))
    rng_smt, rng_noise, rng_pert = (np.random.default_rng(s) for s in seq.spawn(3))
    leg = [names.actuators.index(m) for m in names.leg]
    n_act = len(names.actuators)

    # Noise phase: redraw every noise_step; the last step may be shorter.
    edges = np.append(np.arange(0.0, p.noise_duration, p.noise_step), p.noise_duration)
    edges = edges[np.append(np.diff(edges) > 1e-12, True)]
    breaks = [edges[:-1]]
    rows = [np.zeros((len(edges) - 1, n_act))]
    rows[0][:, leg] = rng_noise.uniform(0.0, p.noise_level, size=(len(edges) - 1, len(leg)))
    if p.settle_time > 0:
        breaks.append([p.noise_duration])
        rows.append(np.zeros((1, n_act)))

    # Twitch slots.
    muscles = rng_smt.integers(len(names.leg), size=p.n_smt)
    starts = p.noise_duration + p.settle_time + p.slot_duration * np.arange(p.n_smt)
    twitch_rows = np.zeros((2 * p.n_smt, n_act))
    twitch_rows[0::2][np.arange(p.n_smt), [leg[m] for m in muscles]] = p.smt_amplitude
    breaks.append(np.ravel(np.column_stack([starts, starts + p.smt_duration])))
    rows.append(twitch_rows)
    schedule = Schedule(np.append(np.concatenate(breaks), p.duration), np.vstack(rows), names.actuators)

    # Perturbations: one chance per slot, drawn whatever p is (and for the
    # noise phase whether or not it is perturbed), so that the stream is used
    # identically for every p. Each entry: earliest and latest start.
    d = p.perturbation_length
    if p.perturbation_placement == "slot":
        windows = [(s, s + p.slot_duration - d) for s in starts]
    else:
        windows = [(max(s - d, p.noise_duration), s + p.smt_duration) for s in starts]
    events = []
    for k, (lo, hi) in enumerate([(0.0, p.noise_duration - d), *windows]):
        hit, which, u = rng_pert.random(), rng_pert.integers(len(names.external)), rng_pert.random()
        if k == 0 and not p.perturb_noise_phase:
            continue
        if hit < p.perturbation_probability and p.perturbation_level > 0:
            events.append((float(lo + u * (hi - lo)), names.external[which]))
    for start, muscle in events:
        schedule = _add_pulse(schedule, muscle, start, p.perturbation_length, p.perturbation_level)

    twitches = tuple((float(t), names.leg[m]) for t, m in zip(starts, muscles))
    return ProtocolPlan(schedule.merged(), float(p.noise_duration), twitches, tuple(events))


def _seed(seed):
    return check.integer("seed", seed, minimum=0)


def _add_pulse(schedule, muscle, start, duration, level):
    """``schedule`` with ``level`` added to ``muscle`` on ``[start, start + duration)``."""
    stop = min(start + duration, schedule.duration)
    breaks = np.union1d(schedule.breaks, [start, stop])
    levels = schedule.level_at(breaks[:-1]).copy()
    inside = (breaks[:-1] >= start) & (breaks[:-1] < stop)
    levels[inside, schedule.actuators.index(muscle)] += level
    return Schedule(breaks, levels, schedule.actuators)


def reflex_stimulus(muscle="RQ", amplitude=2.0, start=0.5, ramp=0.0, duration=3.0, total=4.0, steps=10, *,
                    names=HIP):
    """Schedule of the reflex test: an external muscle stretches a leg muscle.

    By default the external muscle switches on at ``start`` with activation
    ``amplitude`` (the twitch's) and holds it for ``duration``. With
    ``ramp > 0`` the activation instead rises in a staircase of ``steps``
    steps over ``ramp`` seconds. A ramp slow enough to keep the leg from
    swinging also keeps the stretch speed inside the length sensors' noise
    band, so the reflex never fires; the step is the default.

    Parameters
    ----------
    muscle : str
        Leg muscle to stretch: ``"RQ"``, ``"RB"``, ``"LQ"`` or ``"LB"`` on the
        hip. The Quadriceps is stretched by the leg's Ext2 (behind), the
        Biceps by its Ext1 (in front): ``names.stretcher``.
    amplitude : float
        Final activation of the external muscle.
    start, ramp, duration : float
        When the stretch begins, how long it takes to build up and how long
        it lasts in all, in s.
    total : float
        Length of the test in s (the thesis's Figure 9 shows 4 s).
    steps : int
        Steps of the staircase (1: a step stimulus).
    names : Channels
        The body's channel names (``model.names``; default the hip's): which
        external muscle stretches ``muscle``, and the schedule's columns.

    Returns
    -------
    Schedule
    """
    if muscle not in names.leg:
        raise ValueError(f"muscle must be one of {', '.join(names.leg)}, got {muscle!r}")
    check.positive("amplitude", amplitude)
    check.non_negative("start", start)
    check.non_negative("ramp", ramp)
    check.positive("duration", duration)
    check.positive("total", total)
    check.integer("steps", steps, minimum=1)
    if ramp >= duration:
        raise ValueError(f"ramp ({ramp} s) must be shorter than duration ({duration} s)")
    if start + duration > total:
        raise ValueError(f"total ({total} s) must cover start + duration ({start + duration} s)")
    external = names.stretcher[muscle]
    segments = [(start, {})] if start > 0 else []
    n = steps if ramp > 0 else 1
    for k in range(1, n):
        segments.append((ramp / n, {external: amplitude * k / n}))
    segments.append((duration - (ramp / n) * (n - 1), {external: amplitude}))
    if total > start + duration:
        segments.append((total - start - duration, {}))
    return Schedule.from_segments(segments, names.actuators)
