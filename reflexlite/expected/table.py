"""Which signs the learner should find: an expected table, and a learned table's check against it.

An :class:`ExpectedTable` holds one expected sign of ``Q`` per motor and
sensor (``+1`` excitatory, ``-1`` inhibitory, ``0`` no connection) and the
entries it leaves undecided ("either": any learned sign, or none, is
accepted). Two things give one: the thesis's table for the hip
(:func:`reflexlite.expected.thesis.thesis_table`) and a body's own mechanics
(:meth:`reflexlite.expected.prediction.Prediction.expected`).
:meth:`ExpectedTable.check` compares a fitted learner with it and returns a
:class:`ConnectivityCheck`; an experiment's configuration gives the table
its check uses (:meth:`reflexlite.experiments.config.ExperimentConfig.expected`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .. import _validate as check
from ..channels import Channels

#: What an expected table is based on.
BASES = ("thesis", "prediction")


@dataclass(frozen=True)
class ConnectivityCheck:
    """A learned sign matrix compared with the expected one.

    Attributes
    ----------
    expected, learned : ndarray of int, shape (M, S)
        Sign matrices.
    motor_names, sensor_names : tuple of str
        Row and column labels.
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


@dataclass(frozen=True, eq=False)
class ExpectedTable:  # dataclass fields: numpydoc ignore=PR02
    """The signs a learner should find on a body's motors and sensors (an immutable record).

    Parameters
    ----------
    motor_names, sensor_names : tuple of str
        Row and column labels.
    signs : ndarray of int, shape (M, S)
        Expected sign of every entry of ``Q``.
    either : ndarray of bool, shape (M, S)
        Entries too small to predict: any learned sign, or none, is accepted
        (all False in the thesis's table).
    names : Channels
        The body's channel names: which limb each channel belongs to (for
        counting cross-leg connections).
    basis : {"thesis", "prediction"}
        The thesis's table, or a body's predicted one.

    Raises
    ------
    ValueError
        If the arrays do not match the names.
    """

    motor_names: tuple
    sensor_names: tuple
    signs: np.ndarray
    either: np.ndarray
    names: Channels
    basis: str = "thesis"

    def __post_init__(self):
        set_ = object.__setattr__
        set_(self, "motor_names", tuple(self.motor_names))
        set_(self, "sensor_names", tuple(self.sensor_names))
        shape = (len(self.motor_names), len(self.sensor_names))
        signs = np.asarray(self.signs, dtype=int)
        either = np.asarray(self.either, dtype=bool)
        if signs.shape != shape or either.shape != shape:
            raise ValueError(f"signs and either must have shape {shape} (motors x sensors), "
                             f"got {signs.shape} and {either.shape}")
        if not np.all(np.isin(signs, (-1, 0, 1))):
            raise ValueError("signs must hold only -1, 0 and 1")
        if not isinstance(self.names, Channels):
            raise ValueError(f"names must be a Channels record, got {type(self.names).__name__}")
        check.choice("basis", self.basis, BASES)
        signs.flags.writeable = either.flags.writeable = False
        set_(self, "signs", signs)
        set_(self, "either", either)

    def on(self, motor_names, sensor_names):
        """The table on the given channels, by name (a sensor it does not name is expected unconnected).

        Parameters
        ----------
        motor_names, sensor_names : sequence of str
            A learner's rows and columns (``motor_names_``, ``sensor_names_``).

        Returns
        -------
        ExpectedTable
            Rows and columns in that order.

        Raises
        ------
        ValueError
            If a motor is not one of the table's.
        """
        rows = {m: i for i, m in enumerate(self.motor_names)}
        cols = {s: j for j, s in enumerate(self.sensor_names)}
        signs = np.zeros((len(motor_names), len(sensor_names)), dtype=int)
        either = np.zeros(signs.shape, dtype=bool)
        for i, motor in enumerate(motor_names):
            if motor not in rows:
                raise ValueError(f"motor_names: {motor!r} is not one of the motors "
                                 f"{', '.join(self.motor_names)}")
            for j, sensor in enumerate(sensor_names):
                if sensor in cols:
                    signs[i, j] = self.signs[rows[motor], cols[sensor]]
                    either[i, j] = self.either[rows[motor], cols[sensor]]
        return ExpectedTable(tuple(motor_names), tuple(sensor_names), signs, either, self.names, self.basis)

    def check(self, learned, motor_names=None, sensor_names=None):
        """Compare a learned connectivity with this table; "either" entries are not counted.

        Parameters
        ----------
        learned : ConnectivityLearner or array_like, shape (M, S)
            A fitted learner (its ``Q_`` and channel names), or a learned
            ``Q`` or its signs with ``motor_names`` and ``sensor_names``.
        motor_names, sensor_names : sequence of str, optional
            The rows and columns of a matrix ``learned`` (a learner brings its own).

        Returns
        -------
        ConnectivityCheck

        Raises
        ------
        ValueError
            If a matrix comes without its names, its shape does not match
            them, or a motor is not one of the table's.
        """
        if hasattr(learned, "Q_"):
            q, motor_names, sensor_names = learned.Q_, learned.motor_names_, learned.sensor_names_
        elif motor_names is None or sensor_names is None:
            raise ValueError("check: give motor_names and sensor_names with a matrix (a fitted learner "
                             "brings its own)")
        else:
            q = learned
        got = np.sign(check.finite_array("learned", q, ndim=2)).astype(int)
        want = self.on(motor_names, sensor_names)
        if got.shape != want.signs.shape:
            raise ValueError(f"learned has shape {got.shape}, expected {want.signs.shape}")
        limbs = [self.names.limb_of(s) for s in want.sensor_names]
        cross = np.array([[limb is not None and limb != self.names.limb_of(m) for limb in limbs]
                          for m in want.motor_names], dtype=bool).reshape(got.shape)
        wrong, missing, false = sign_disagreements(got, want.signs, ~want.either)
        return ConnectivityCheck(
            expected=want.signs.copy(),
            learned=got,
            motor_names=want.motor_names,
            sensor_names=want.sensor_names,
            false_connections=false,
            missing_connections=missing,
            wrong_signs=wrong,
            cross_leg=int(np.sum((got != 0) & cross)),
            either=None if self.basis == "thesis" else want.either.copy(),
            basis=self.basis,
        )

    def text(self):
        """The signs as text: ``+``, ``-``, ``0``, ``?`` for either.

        Returns
        -------
        str
            One line per motor, one column per sensor, with a header line.
        """
        sym = {1: "+", -1: "-", 0: "0"}
        width = max(len(s) for s in self.sensor_names + self.motor_names)
        lines = [" " * width + " " + " ".join(s.rjust(width) for s in self.sensor_names)]
        for i, m in enumerate(self.motor_names):
            cells = ["?" if self.either[i, j] else sym[int(self.signs[i, j])]
                     for j in range(len(self.sensor_names))]
            lines.append(m.rjust(width) + " " + " ".join(c.rjust(width) for c in cells))
        return "\n".join(lines)
