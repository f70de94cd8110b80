"""The cycled twitch schedule: every leg muscle twitched once per cycle, in a seeded random order.

The thesis's protocol (:func:`reflexlite.protocol.learning_schedule`) draws
each twitch's muscle independently; here every cycle holds each leg muscle
once, in an order drawn from a seeded :class:`numpy.random.Generator`
(:func:`twitch_order`), so a window of one cycle holds every muscle.
:func:`twitch_slots` lays an order out as twitch slots (twitch, then wait)
and :func:`cycled_schedule` builds the whole schedule: the protocol's noise
phase, its settle, then the slots. The change of morphology
(:mod:`reflexlite.studies.morphology`) and the learned-against-predicted tests use it.
"""

from __future__ import annotations

import numpy as np

from . import _validate as check
from .channels import Channels
from .protocol import ProtocolParams
from .simulation.schedule import Schedule

# Every bad input raises ValueError, even a wrong type (the package's convention).
# ruff: noqa: TRY004


def twitch_order(muscles, n_cycles, rng):
    """Twitched muscles, ``n_cycles`` cycles each holding every muscle once in a random order.

    Parameters
    ----------
    muscles : sequence of str
    n_cycles : int
    rng : numpy.random.Generator

    Returns
    -------
    list of str
    """
    muscles = list(muscles)
    n_cycles = check.integer("n_cycles", n_cycles, minimum=0)
    if not isinstance(rng, np.random.Generator):
        raise ValueError(f"rng must be a numpy.random.Generator, got {type(rng).__name__}")
    return [muscles[k] for _ in range(n_cycles) for k in rng.permutation(len(muscles))]


def twitch_slots(names, order, params, lead=0.0):
    """A schedule of twitch slots (twitch then wait) in the given order, after ``lead`` s of rest.

    Parameters
    ----------
    names : Channels
        The model's channel names.
    order : sequence of str
        The twitched leg muscles, one slot each.
    params : ProtocolParams
        Twitch amplitude and duration, wait.
    lead : float
        Rest before the first slot, s.

    Returns
    -------
    Schedule
    """
    rows, breaks = [], [0.0]
    n_act = len(names.actuators)
    if lead > 0:
        rows.append(np.zeros(n_act))
        breaks.append(lead)
    for muscle in order:
        row = np.zeros(n_act)
        row[names.actuators.index(muscle)] = params.smt_amplitude
        rows += [row, np.zeros(n_act)]
        breaks += [breaks[-1] + params.smt_duration, breaks[-1] + params.slot_duration]
    return Schedule(np.array(breaks), np.array(rows), names.actuators)


def cycled_schedule(names, n_cycles, seed=0, params=None):
    """The protocol's noise phase and settle, then ``n_cycles`` cycles of every leg muscle's twitch.

    Parameters
    ----------
    names : Channels
        The model's channel names (``model.names``).
    n_cycles : int
    seed : int
        Seed of the noise and of the twitch order.
    params : ProtocolParams, optional
        Noise, twitch and wait settings (its ``n_smt`` and perturbations are unused).

    Returns
    -------
    schedule : Schedule
    rest_until : float
        End of the noise phase (the learner's ``rest_until``).
    order : list of str
        The twitched muscles.
    """
    p = ProtocolParams() if params is None else params
    if not isinstance(names, Channels):
        raise ValueError(f"names must be a Channels record (model.names), got {type(names).__name__}")
    rng_noise, rng_order = (np.random.default_rng(s) for s in
                            np.random.SeedSequence(check.integer("seed", seed, minimum=0)).spawn(2))
    leg = [names.actuators.index(m) for m in names.leg]
    edges = np.append(np.arange(0.0, p.noise_duration, p.noise_step), p.noise_duration)
    levels = np.zeros((len(edges) - 1, len(names.actuators)))
    levels[:, leg] = rng_noise.uniform(0.0, p.noise_level, size=(len(edges) - 1, len(leg)))
    noise = Schedule(edges, levels, names.actuators)
    order = twitch_order(names.leg, n_cycles, rng_order)
    schedule = noise.then(twitch_slots(names, order, p, lead=p.settle_time)).merged()
    return schedule, float(p.noise_duration), order
