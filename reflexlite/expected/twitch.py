"""One twitch of one muscle from rest, through the full nonlinear limb and muscle laws.

The linear prediction (:mod:`reflexlite.expected.linear`) replaces a twitch
by a constant 1 N tension. A thesis twitch (activation 2 for 0.5 s) is far
from that: the Hill muscle's force halves at a few cm/s of shortening (its
force-velocity term is quadratic in the speed, so it has no linear part at
rest), and an ECCEROBOT twitch is a motor current winding a spool. Where a
length response is a near-cancellation of a joint's own torque and the
coupling from the other joint (a hip muscle's length during a knee
muscle's twitch), the force profile decides its sign. :func:`twitch_readings`
runs the twitch itself: the model under a schedule of that one twitch, from
its rest state, simulated (:func:`~reflexlite.simulation.simulate`, LSODA at
tight tolerances) and read as the sensors read it. No noise, no learner.
"""

from __future__ import annotations

import numpy as np

from .. import _validate as check
from ..simulation.schedule import Schedule
from ..simulation.simulate import simulate

#: Solver settings of a predicted twitch: tight, so that the prediction's own error is far below
#: the margins that make an entry "either".
TWITCH_SOLVER = {"method": "LSODA", "rtol": 1e-9, "atol": 1e-12}


def twitch_readings(model, muscle, amplitude, duration, times, sample_rate):
    """Lengths and forces of a limb's muscles at ``times`` after ``muscle`` twitches from rest.

    Parameters
    ----------
    model : BodyModel
        The body and its muscle models.
    muscle : str
        The leg muscle that twitches (``"RHF"``); its limb's muscles are read.
    amplitude, duration : float
        Activation and length (s) of the twitch, which starts at 0.
    times : array_like
        Sample times (s, ``>= 0``) to read, each a whole number of samples
        at ``sample_rate``.
    sample_rate : float
        The sensors' rate in Hz: a force sample reads the command applied
        over the interval before it (the simulator's sample-and-hold
        convention).

    Returns
    -------
    lengths, forces : ndarray, shape (m, len(times))
        Path lengths in m and forces in N of the limb's ``m`` own muscles.

    Raises
    ------
    ValueError
        If a time is negative or off the sample grid, or ``muscle`` is no
        leg muscle of the model.
    """
    names = model.names
    if muscle not in names.leg:
        raise ValueError(f"muscle must be one of {', '.join(names.leg)}, got {muscle!r}")
    rate = check.positive("sample_rate", sample_rate)
    times = check.finite_array("times", times, ndim=1)
    samples = np.rint(times * rate)
    if np.any(times < 0) or np.any(np.abs(samples / rate - times) > 1e-9):
        raise ValueError(f"times must be non-negative whole numbers of samples at {rate:g} Hz, got {times}")
    duration = check.positive("duration", duration)
    total = max(float(samples.max()) / rate, duration)
    segments = [(duration, {muscle: check.positive("amplitude", amplitude)})]
    if total > duration + 1e-12:
        segments.append((total - duration, {}))
    schedule = Schedule.from_segments(segments, actuators=names.actuators)
    rest = model.rest_state()
    rec = simulate(model, schedule, sample_rate=rate, initial_state=rest, **TWITCH_SOLVER)
    # the simulator's first sample reads the first command already (open loop); the twitch's
    # start must read the rest before it
    before = model.channels(rest[:, None], np.zeros(len(names.actuators)))
    index = samples.astype(int)
    limb = names.limb_muscles(names.limb_of(names.motor(muscle)))

    def read(channel):
        return np.where(index == 0, before[channel][0], rec.channel(channel)[index])

    return (np.array([read(names.length(m)) for m in limb]), np.array([read(names.force(m)) for m in limb]))
