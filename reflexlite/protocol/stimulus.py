"""The reflex test's stimulus: an external muscle stretches a leg muscle."""

from __future__ import annotations

from .. import _validate as check
from ..bodies.hip import HIP
from ..simulation.schedule import Schedule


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
