"""The connectivity the thesis expects: its table of signs for the hip, for each muscle model.

Signs of Q per leg (SPEC, from thesis sections 5.1 and 5.3; the
physiological muscle's derived below); across legs all 0:

======================  ======  ======  ======  ======
motor                   F_RQ    F_RB    L_RQ    L_RB
======================  ======  ======  ======  ======
Hill, M_RQ              -       0       +       -
Hill, M_RB              0       -       -       +
ECCEROBOT, M_RQ         -       -       +       -
ECCEROBOT, M_RB         -       -       -       +
physiological, M_RQ     -       -       +       -
physiological, M_RB     -       -       -       +
======================  ======  ======  ======  ======

Myotatic reflex: ``L_X -> M_X`` excitatory. Reciprocal inhibition:
``L_X -> M_antagonist`` inhibitory. Reverse myotatic: ``F_X -> M_X``
inhibitory; with the non-back-drivable ECCEROBOT gearbox also
``F_X -> M_antagonist``.

The physiological muscle (:mod:`reflexlite.muscles.physiological`), derived
from its law, not fitted to a learner. Eq. 9's sign is that of minus the
sensor's change while the motor is active. A twitch of the agonist raises its
own active force (``-``), shortens it (``+``) and stretches the antagonist
(``-``), as with the Hill muscle. The antagonist's force is where the two
models part: the Hill muscle's passive spring (1 N/m) changes by 0.01 N
over a twitch's 1 cm, but the physiological passive curve rises
exponentially from the optimal length, where the fibres sit with the leg
hanging, so the stretched antagonist's force climbs from 0 to about 0.15 N
during the twitch and falls back as the leg swings back (measured, default
parameters): a force that rises while the motor is active, an inhibitory
connection ``F_antagonist -> M``, the ECCEROBOT sign for another reason
(there the cord is pulled against a locked gearbox). It is a weak response,
5 % of the sensor's own twitch force: some rules miss it (the book's page
"Learning rules compared"). The MuJoCo muscle hip of
``benchmarks/mujoco_muscle_hip.py``, also with a passive force-length
curve, has the same table.
"""

from __future__ import annotations

import numpy as np

from .. import _validate as check
from ..bodies.hip import HIP
from .table import ExpectedTable

#: Muscle models with an expected table, and whether it has the inhibitory
#: antagonist-force connection (the module docstring says why).
EXPECTED_MODELS = {"hill": False, "eccerobot": True, "physiological": True}


def thesis_table(muscle, names=HIP):
    """The thesis's expected table (the module docstring) for a muscle model.

    Per leg muscle ``X`` with antagonist ``Y``: ``F_X -> M_X`` inhibitory
    (reverse myotatic), ``L_X -> M_X`` excitatory (myotatic), ``L_Y -> M_X``
    inhibitory (reciprocal inhibition), and for the ECCEROBOT and the
    physiological muscle also ``F_Y -> M_X`` inhibitory; everything else,
    the other leg's sensors included, unconnected.

    Parameters
    ----------
    muscle : {"hill", "eccerobot", "physiological"}
        Leg-muscle model.
    names : Channels, default HIP
        The body's channel names: its leg muscles and their antagonists
        (:data:`~reflexlite.bodies.hip.HIP`, the thesis's hip).

    Returns
    -------
    ExpectedTable
        On ``names.motor_names`` and ``names.sensor_names``, nothing "either".

    Raises
    ------
    ValueError
        If ``muscle`` has no expected table.
    """
    check.choice("muscle", muscle, set(EXPECTED_MODELS))
    motors, sensors = names.motor_names, names.sensor_names
    signs = np.zeros((len(motors), len(sensors)), dtype=int)
    for i, motor in enumerate(motors):
        m = names.muscle_of(motor)
        other = names.antagonist[m]
        table = {names.force(m): -1, names.length(m): +1, names.length(other): -1}
        if EXPECTED_MODELS[muscle]:
            table[names.force(other)] = -1
        for j, sensor in enumerate(sensors):
            signs[i, j] = table.get(sensor, 0)
    return ExpectedTable(motors, sensors, signs, np.zeros(signs.shape, dtype=bool), names, "thesis")
