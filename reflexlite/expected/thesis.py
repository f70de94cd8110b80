"""The connectivity the thesis expects, and a comparison of a learned Q against it.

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

from dataclasses import dataclass

import numpy as np

from .._validate import choice
from ..bodies.hip import HIP

#: Muscle models with an expected table, and whether it has the inhibitory
#: antagonist-force connection (the module docstring says why).
EXPECTED_MODELS = {"hill": False, "eccerobot": True, "physiological": True}


def expected_signs(muscle, motor_names, sensor_names, *, names=HIP, prediction=None):
    """Expected sign matrix (-1, 0, +1) of Q, shape (len(motor_names), len(sensor_names)).

    The thesis's table (module docstring) by default; for a body other than
    the hip, the table its mechanics predict (``prediction``).

    Parameters
    ----------
    muscle : {"hill", "eccerobot", "physiological"}
        Leg-muscle model.
    motor_names : sequence of str
        Motor channels ``M_X`` of the leg muscles X of ``names``.
    sensor_names : sequence of str
        Sensor channels ``F_X`` / ``L_X``; any other channel is expected to be
        unconnected.
    names : Channels, default HIP
        The body's channel names (``model.names``): its leg muscles and
        their antagonists.
    prediction : Prediction, optional
        The body's predicted table (:func:`reflexlite.expected.predict`):
        its signs, by channel name, replace the thesis's (length signs from
        the linearised body's pulse response, force signs from the muscle
        model); channels it does not name are expected unconnected.
        ``muscle`` is then not consulted.

    Returns
    -------
    numpy.ndarray of int
    """
    if prediction is not None:
        return _predicted(prediction, motor_names, sensor_names)[0]
    choice("muscle", muscle, set(EXPECTED_MODELS))
    signs = np.zeros((len(motor_names), len(sensor_names)), dtype=int)
    for i, motor in enumerate(motor_names):
        if motor not in names.motor_names:
            raise ValueError(f"motor_names: {motor!r} is not one of the motors "
                             f"{', '.join(names.motor_names)}")
        m = names.muscle_of(motor)
        other = names.antagonist[m]
        table = {names.force(m): -1, names.length(m): +1, names.length(other): -1}
        if EXPECTED_MODELS[muscle]:
            table[names.force(other)] = -1
        for j, sensor in enumerate(sensor_names):
            signs[i, j] = table.get(sensor, 0)
    return signs


@dataclass(frozen=True)
class ConnectivityCheck:
    """A learned sign matrix compared with the expected one.

    Attributes
    ----------
    expected, learned : ndarray of int, shape (M, S)
        Sign matrices.
    false_connections : int
        Learned connections where none is expected.
    missing_connections : int
        Expected connections not learned.
    wrong_signs : int
        Connections learned with the opposite sign.
    cross_leg : int
        Learned connections from one leg's sensors to the other leg's motors.
    either : ndarray of bool, shape (M, S), optional
        Entries the prediction could not decide ("either"): not counted
        above. None for the thesis's table (every entry counted).
    basis : str
        ``"thesis"`` (the thesis's table) or ``"prediction"`` (the body's
        predicted table).
    """

    expected: np.ndarray
    learned: np.ndarray
    motor_names: tuple
    sensor_names: tuple
    false_connections: int
    missing_connections: int
    wrong_signs: int
    cross_leg: int
    either: np.ndarray | None = None
    basis: str = "thesis"

    @property
    def correct(self):  # property: numpydoc ignore=RT01
        """True when the learned signs equal the expected ones everywhere (the strict criterion)."""
        return self.false_connections == 0 and self.missing_connections == 0 and self.wrong_signs == 0

    @property
    def score(self):  # property: numpydoc ignore=RT01
        """Fraction of the M x S entries whose learned sign equals the expected one, zeros included.

        The per-entry criterion: the thesis judged its matrices by eye, on
        which a few small spurious entries would not show. 1 exactly when
        :attr:`correct`.
        """
        same = self.learned == self.expected
        if self.either is not None:  # undecided entries agree with any sign
            same = same | self.either
        return float(np.mean(same)) if self.expected.size else 1.0

    def to_dict(self):
        """JSON-ready summary.

        Returns
        -------
        dict
            The verdict, the score, the counts, and both matrices as nested lists.
        """
        return {
            "correct": self.correct,
            "score": self.score,
            "false_connections": self.false_connections,
            "missing_connections": self.missing_connections,
            "wrong_signs": self.wrong_signs,
            "cross_leg": self.cross_leg,
            "expected": self.expected.tolist(),
            "learned": self.learned.tolist(),
            "basis": self.basis,
            "either": None if self.either is None else self.either.tolist(),
        }


def sign_disagreements(got, want, firm):
    """Count the disagreements of a learned sign matrix with an expected one.

    Parameters
    ----------
    got, want : ndarray of int
        Learned and expected signs (-1, 0, 1), the same shape.
    firm : ndarray of bool
        The entries that count (the others are "either").

    Returns
    -------
    tuple of int
        ``(wrong_signs, missing, false)``: both nonzero with opposite signs,
        expected but not learned, learned but not expected.
    """
    return (int(np.sum(firm & (got != 0) & (want != 0) & (got != want))),
            int(np.sum(firm & (got == 0) & (want != 0))),
            int(np.sum(firm & (got != 0) & (want == 0))))


def _predicted(prediction, motor_names, sensor_names):
    # the prediction's signs and "either" entries on these channels, by name
    rows = {m: i for i, m in enumerate(prediction.motor_names)}
    cols = {s: j for j, s in enumerate(prediction.sensor_names)}
    signs = np.zeros((len(motor_names), len(sensor_names)), dtype=int)
    either = np.zeros(signs.shape, dtype=bool)
    for i, motor in enumerate(motor_names):
        if motor not in rows:
            raise ValueError(f"motor_names: {motor!r} is not one of the predicted motors "
                             f"{', '.join(prediction.motor_names)}")
        for j, sensor in enumerate(sensor_names):
            if sensor in cols:
                signs[i, j] = prediction.signs[rows[motor], cols[sensor]]
                either[i, j] = prediction.either[rows[motor], cols[sensor]]
    return signs, either


def check_connectivity(learned, muscle, motor_names, sensor_names, *, names=HIP, prediction=None):
    """Compare a learned sign matrix with :func:`expected_signs`.

    Parameters
    ----------
    learned : array_like, shape (M, S)
        Learned Q or its sign matrix.
    muscle : {"hill", "eccerobot", "physiological"}
    motor_names, sensor_names : sequence of str
    names : Channels, default HIP
        The body's channel names; a sensor of another limb than the motor's
        (by ``names.limb``) is a cross-leg connection.
    prediction : Prediction, optional
        Check against the body's predicted table instead of the thesis's
        (:func:`expected_signs`); its "either" entries are not counted.

    Returns
    -------
    ConnectivityCheck
    """
    got = np.sign(np.asarray(learned, dtype=float)).astype(int)
    if prediction is None:
        want, either = expected_signs(muscle, motor_names, sensor_names, names=names), None
    else:
        want, either = _predicted(prediction, motor_names, sensor_names)
    if got.shape != want.shape:
        raise ValueError(f"learned has shape {got.shape}, expected {want.shape}")
    limbs = [names.limb_of(s) for s in sensor_names]
    cross = np.array([[limb is not None and limb != names.limb_of(m) for limb in limbs]
                      for m in motor_names], dtype=bool)
    firm = np.ones(want.shape, dtype=bool) if either is None else ~either
    wrong, missing, false = sign_disagreements(got, want, firm)
    return ConnectivityCheck(
        expected=want,
        learned=got,
        motor_names=tuple(motor_names),
        sensor_names=tuple(sensor_names),
        false_connections=false,
        missing_connections=missing,
        wrong_signs=wrong,
        cross_leg=int(np.sum((got != 0) & cross)),
        either=either,
        basis="thesis" if prediction is None else "prediction",
    )
