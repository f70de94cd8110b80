"""A limb: one chain, its muscles and the external muscles that perturb it.

A :class:`Limb` is a mechanically independent subsystem: the pelvis is
fixed, so nothing couples one limb's state to another's. Its ODE state is its
own, ``[q_1..q_n, dq_1..dq_n]`` followed by the internal states of its
muscles' laws, and its right-hand side (:func:`reflexlite.model.ode.limb_rhs`)
reads that state alone. A simulator may therefore integrate each limb on its own (a
quiet leg takes long steps and is not restarted when the other leg's
muscles switch), or concatenate the limbs' states and call every limb's
right-hand side on its slice.

Muscles. ``muscles`` are the limb's own (each has a motor and ``F_``/``L_``
sensors); ``externals`` stand for the environment (stimuli, perturbations,
the reflex test's stretch). ``stretches`` says, as data, which of the limb's
muscles each external muscle lengthens when it pulls (the reflex test
stretches a muscle with one of its externals);
:func:`reflexlite.expected.prediction.stretch_response` computes it from the body.
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass

import numpy as np

from .chain import Chain
from .paths import _MIN_PIECE, MusclePath, lengthening_speed, moment_arms, path_law, path_length

# Every bad input raises ValueError, even a wrong type (the package's convention).
# ruff: noqa: TRY004


def _named_paths(field, value):
    try:
        pairs = tuple(value.items()) if isinstance(value, dict) else tuple(value)
        out = tuple((name, path) for name, path in pairs)
    except (TypeError, ValueError):
        raise ValueError(f"{field} must be a mapping or pairs of name -> MusclePath, got {value!r}") from None
    for name, path in out:
        if not isinstance(name, str) or not name:
            raise ValueError(f"{field}: muscle names must be non-empty strings, got {name!r}")
        if not isinstance(path, MusclePath):
            raise ValueError(f"{field}[{name!r}] must be a MusclePath, got {type(path).__name__}")
    return out


def _name_map(field, value, keys, values):
    # pairs name -> name (values among `values`, or any string), keys among `keys`
    try:
        pairs = tuple(value.items()) if isinstance(value, dict) else tuple(value)
        out = tuple((k, v) for k, v in pairs)
    except (TypeError, ValueError):
        raise ValueError(f"{field} must be a mapping or pairs of name -> name, got {value!r}") from None
    for k, v in out:
        if k not in keys:
            raise ValueError(f"{field}: {k!r} is not one of the limb's muscles ({', '.join(keys)})")
        if not isinstance(v, str) or not v:
            raise ValueError(f"{field}[{k!r}] must be a non-empty string, got {v!r}")
        if values is not None and (v not in values or v == k):
            raise ValueError(f"{field}[{k!r}] must be another of the limb's muscles, got {v!r}")
    return out


@dataclass(frozen=True)
class Limb:  # dataclass fields: numpydoc ignore=PR02
    """One limb: a chain with its muscles and external muscles (an immutable, validated record).

    Parameters
    ----------
    chain : Chain
        The limb's segments and joints.
    muscles : mapping or pairs of str -> MusclePath
        The limb's muscles (short codes: ``"Q"``, ``"HAM"``, ...), in channel order.
    externals : mapping or pairs of str -> MusclePath
        External muscles (``"E1"``, ...).
    stretches : mapping or pairs of str -> tuple of str
        For each external muscle, the muscles it lengthens when it pulls.
    antagonists : mapping or pairs of str -> str, optional
        A muscle's antagonist (another of the limb's muscles), for the
        channel names (:meth:`reflexlite.bodies.planar.PlanarBody.channels`);
        a muscle left out gets the muscle whose moment arms oppose its own most.
    labels : mapping or pairs of str -> str, optional
        Readable names of muscles and externals (default: their codes).
    reflex_stretchers : mapping or pairs of str -> str, optional
        For a muscle several externals stretch, the one the reflex test pulls
        with (one of those ``stretches`` names for it); a muscle left out
        gets its one stretcher, or the one that lengthens it most
        (:meth:`reflexlite.bodies.planar.PlanarBody.channels`).
    """

    chain: Chain
    muscles: tuple
    externals: tuple = ()
    stretches: tuple = ()
    antagonists: tuple = ()
    labels: tuple = ()
    reflex_stretchers: tuple = ()

    def __post_init__(self):
        if not isinstance(self.chain, Chain):
            raise ValueError(f"chain must be a Chain, got {type(self.chain).__name__}")
        muscles = _named_paths("muscles", self.muscles)
        externals = _named_paths("externals", self.externals)
        if not muscles:
            raise ValueError("muscles must hold at least one muscle")
        names = [n for n, _ in muscles + externals]
        if len(set(names)) != len(names):
            raise ValueError(f"muscle names must be unique across muscles and externals, got {names}")
        for name, path in muscles + externals:
            try:
                path_law(path, self.chain)
            except ValueError as err:
                raise ValueError(f"{name}: {err}") from None
        given = dict(self.stretches)
        for ext in given:
            if ext not in dict(externals):
                raise ValueError(f"stretches: {ext!r} is not an external muscle "
                                 f"({', '.join(n for n, _ in externals)})")
        stretches = []
        for ext, _ in externals:  # every external gets an entry, possibly stretching nothing
            targets = given.get(ext, ())
            targets = (targets,) if isinstance(targets, str) else tuple(targets)
            bad = [t for t in targets if t not in dict(muscles)]
            if bad:
                raise ValueError(f"stretches[{ext!r}]: {bad[0]!r} is not one of the limb's muscles")
            stretches.append((ext, targets))
        for name, path in muscles + externals:
            short = [k for k, piece in enumerate(_piece_lengths(path, self.chain)) if piece < _MIN_PIECE]
            if short:
                raise ValueError(f"{name}: points {short[0]} and {short[0] + 1} coincide "
                                 "at the hanging posture")
        antagonists = _name_map("antagonists", self.antagonists, dict(muscles), dict(muscles))
        labels = _name_map("labels", self.labels, dict(muscles + externals), None)
        reflex = _name_map("reflex_stretchers", self.reflex_stretchers, dict(muscles), dict(externals))
        for m, e in reflex:
            if m not in dict(stretches)[e]:
                raise ValueError(f"reflex_stretchers[{m!r}]: {e!r} does not stretch {m!r} (stretches)")
        set_ = object.__setattr__
        set_(self, "muscles", muscles)
        set_(self, "externals", externals)
        set_(self, "stretches", tuple(stretches))
        set_(self, "antagonists", antagonists)
        set_(self, "labels", labels)
        set_(self, "reflex_stretchers", reflex)

    # -- names and lookup -----------------------------------------------------------------

    @property
    def muscle_names(self):  # property: numpydoc ignore=RT01
        """The limb's own muscles, in channel order."""
        return tuple(n for n, _ in self.muscles)

    @property
    def external_names(self):  # property: numpydoc ignore=RT01
        """The external muscles."""
        return tuple(n for n, _ in self.externals)

    @property
    def all_names(self):  # property: numpydoc ignore=RT01
        """Muscles then externals: the order of the right-hand side's ``kernels``."""
        return self.muscle_names + self.external_names

    def path(self, name):
        """The :class:`MusclePath` of a muscle or external muscle.

        Parameters
        ----------
        name : str
            A muscle's or external muscle's code.

        Returns
        -------
        MusclePath
            Its path.

        Raises
        ------
        ValueError
            If the limb has no muscle of that name.
        """
        table = dict(self.muscles + self.externals)
        try:
            return table[name]
        except KeyError:
            raise ValueError(f"unknown muscle {name!r}; known: {', '.join(table)}") from None

    def stretched_by(self, external):
        """The muscles ``external`` lengthens (from ``stretches``).

        Parameters
        ----------
        external : str
            An external muscle's code.

        Returns
        -------
        tuple of str
            The codes of the limb's muscles it lengthens (possibly none).

        Raises
        ------
        ValueError
            If the limb has no external muscle of that name.
        """
        table = dict(self.stretches)
        if external not in table:
            raise ValueError(f"unknown external muscle {external!r}; known: {', '.join(table)}")
        return table[external]

    def stretchers(self, muscle):
        """The external muscles that lengthen ``muscle`` (from ``stretches``).

        Parameters
        ----------
        muscle : str
            One of the limb's muscles.

        Returns
        -------
        tuple of str
            The codes of the external muscles that lengthen it.

        Raises
        ------
        ValueError
            If the limb has no muscle of that name.
        """
        if muscle not in self.muscle_names:
            raise ValueError(f"unknown muscle {muscle!r}; known: {', '.join(self.muscle_names)}")
        return tuple(e for e, targets in self.stretches if muscle in targets)

    def joint_channels(self, side):
        """The names of the limb's joint angles and speeds as a model and its recordings give them.

        Parameters
        ----------
        side : str
            The limb's key in its body (``"R"``).

        Returns
        -------
        angles, speeds : tuple of str
            ``("q_R",), ("dq_R",)`` for a one-joint limb (the hip);
            ``q_<side><joint>`` and ``dq_<side><joint>`` per joint otherwise
            (``q_Rhip``, ``q_Rknee``).
        """
        joints = self.chain.joints
        suffixes = ("",) if len(joints) == 1 else tuple(j.name for j in joints)
        return tuple(f"q_{side}{j}" for j in suffixes), tuple(f"dq_{side}{j}" for j in suffixes)

    # -- geometry (arrays) --------------------------------------------------------------

    def lengths(self, q):
        """Path lengths of every muscle and external.

        Parameters
        ----------
        q : array_like, shape (n,) or (n, T)
            Joint angles (rad).

        Returns
        -------
        dict of str -> ndarray
            Muscle or external code -> path length in m, shape ``()`` or ``(T,)``.
        """
        return {n: path_length(p, self.chain, q) for n, p in self.muscles + self.externals}

    def hanging_lengths(self, gravity):
        """Path lengths at the chain's hanging posture: what ``params.bind`` takes.

        The posture is :meth:`~reflexlite.bodies.energy.ChainEnergy.hanging_posture`,
        the limb at rest under gravity and its joint springs with the muscles
        removed: straight down for the thesis's hip (as
        :class:`reflexlite.model.body_model.BodyModel` binds its muscles), the knee a
        little flexed on the six-muscle leg, so that every ECCEROBOT cord
        carries its pretension at rest and no Hill muscle is slack.

        Parameters
        ----------
        gravity : float
            Gravitational acceleration in m/s^2.

        Returns
        -------
        dict of str -> float
            Muscle or external code -> path length in m.
        """
        q = self.chain.hanging_posture(gravity)
        return {n: float(v) for n, v in self.lengths(q).items()}

    def moment_arms(self, q):
        """Moment-arm vectors of every muscle and external.

        Parameters
        ----------
        q : array_like, shape (n,) or (n, T)
            Joint angles (rad).

        Returns
        -------
        dict of str -> ndarray
            Muscle or external code -> moment arms in m, one per joint, shape
            ``(n,)`` or ``(n, T)``.
        """
        return {n: moment_arms(p, self.chain, q) for n, p in self.muscles + self.externals}

    def lengthening_speeds(self, q, dq):
        """Lengthening speeds of every muscle and external.

        Parameters
        ----------
        q, dq : array_like, shape (n,) or (n, T)
            Joint angles (rad) and speeds (rad/s).

        Returns
        -------
        dict of str -> ndarray
            Muscle or external code -> lengthening speed in m/s.
        """
        return {n: lengthening_speed(p, self.chain, q, dq) for n, p in self.muscles + self.externals}


def _piece_lengths(path, chain):
    pts = [chain.point_position(f, p, np.zeros(chain.n_joints)) for f, p in path.points]
    return [float(np.hypot(b[0] - a[0], b[1] - a[1])) for a, b in itertools.pairwise(pts)]
