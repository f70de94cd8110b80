"""A planar body: limbs on a fixed pelvis, under gravity.

:class:`PlanarBody` names its limbs by side (``"R"``, ``"L"``: the thesis's
channel order, right first) and holds the gravitational acceleration. The
limbs share nothing but gravity, so the body is a list of independent
subsystems (:class:`~reflexlite.bodies.limb.Limb`); everything a simulator
or a predictor needs is per limb.

Names. A muscle of a limb is named side first, as the thesis names its
channels: the hip's Quadriceps of the right leg is ``"RQ"`` (channels
``M_RQ``, ``F_RQ``, ``L_RQ``), the leg's right hamstrings ``"RHAM"``.
:meth:`PlanarBody.leg_actuators` and :meth:`PlanarBody.external_actuators`
list them in the thesis's order (all limbs' muscles, then all externals),
which is ``HIP.actuators`` for the thesis's hip (:data:`reflexlite.bodies.hip.HIP`).
"""

from __future__ import annotations

import functools
from dataclasses import asdict, dataclass

import numpy as np

from .. import _validate as check
from ..channels import Channels
from ..muscles.hill import HillParams
from .chain import Chain
from .limb import Limb
from .linear import jacobian, pulse_response
from .parts import Joint, Segment
from .paths import MusclePath, moment_arms, path_length

# Every bad input raises ValueError, even a wrong type (the package's convention).
# ruff: noqa: TRY004


@dataclass(frozen=True)
class PlanarBody:  # dataclass fields: numpydoc ignore=PR02
    """Limbs by side on a fixed pelvis (an immutable, validated record).

    Parameters
    ----------
    limbs : mapping or pairs of str -> Limb
        Side letter (``"R"``, ``"L"``) to limb, in channel order.
    gravity : float
        m/s^2 (0 allowed, for tests).
    name : str
        What the body is (``"hip"``, ``"leg"``), for metadata and the CLI.
    """

    limbs: tuple
    gravity: float = 9.81
    name: str = "body"

    def __post_init__(self):
        try:
            pairs = tuple(self.limbs.items()) if isinstance(self.limbs, dict) else tuple(self.limbs)
            pairs = tuple((side, limb) for side, limb in pairs)
        except (TypeError, ValueError):
            raise ValueError(f"limbs must be a mapping or pairs of side -> Limb, "
                             f"got {self.limbs!r}") from None
        if not pairs:
            raise ValueError("limbs must hold at least one limb")
        sides = [s for s, _ in pairs]
        if len(set(sides)) != len(sides) or not all(isinstance(s, str) and s for s in sides):
            raise ValueError(f"limb sides must be unique non-empty strings, got {sides}")
        for side, limb in pairs:
            if not isinstance(limb, Limb):
                raise ValueError(f"limbs[{side!r}] must be a Limb, got {type(limb).__name__}")
        object.__setattr__(self, "limbs", pairs)
        object.__setattr__(self, "gravity", check.non_negative("gravity", self.gravity))
        if not isinstance(self.name, str) or not self.name:
            raise ValueError(f"name must be a non-empty string, got {self.name!r}")

    @property
    def sides(self):  # property: numpydoc ignore=RT01
        """Side letters, in channel order."""
        return tuple(s for s, _ in self.limbs)

    def limb(self, side):
        """The :class:`Limb` of one side.

        Parameters
        ----------
        side : str
            A side letter (``"R"``, ``"L"``).

        Returns
        -------
        Limb
            That side's limb.

        Raises
        ------
        ValueError
            If the body has no limb on that side.
        """
        for s, limb in self.limbs:
            if s == side:
                return limb
        raise ValueError(f"side must be one of {', '.join(self.sides)}, got {side!r}")

    def leg_actuators(self):
        """Every limb's own muscles, side first.

        Returns
        -------
        tuple of str
            Actuator names in channel order (``"RQ", "RB", "LQ", "LB"`` for the hip).
        """
        return tuple(side + m for side, limb in self.limbs for m in limb.muscle_names)

    def external_actuators(self):
        """Every limb's external muscles, side first.

        Returns
        -------
        tuple of str
            Actuator names in channel order (``"RE1", "RE2", "LE1", "LE2"`` for the hip).
        """
        return tuple(side + m for side, limb in self.limbs for m in limb.external_names)

    def actuators(self):
        """All muscles: :meth:`leg_actuators` then :meth:`external_actuators`.

        Returns
        -------
        tuple of str
            Every actuator name, in channel order.
        """
        return self.leg_actuators() + self.external_actuators()

    def split(self, actuator):
        """``(side, muscle)`` of an actuator name, looked up (not sliced).

        Parameters
        ----------
        actuator : str
            An actuator name such as ``"RQ"`` or ``"LE1"``.

        Returns
        -------
        tuple of str
            The side letter and the muscle's code in its limb.

        Raises
        ------
        ValueError
            If no limb has that actuator.
        """
        for side, limb in self.limbs:
            for m in limb.all_names:
                if side + m == actuator:
                    return side, m
        raise ValueError(f"unknown muscle {actuator!r}; known: {', '.join(self.actuators())}")

    def channels(self):
        """The body's channel names (:class:`reflexlite.channels.Channels`), for ``model.names``.

        Leg muscles and externals are named side first, in :meth:`actuators`
        order. A muscle's antagonist is its limb's ``antagonists`` entry, or
        else the muscle whose moment arms at the hanging posture oppose its
        own most. Its *stretcher* (the external muscle the reflex test pulls
        with) is the limb's ``reflex_stretchers`` entry, else its one entry in
        ``stretches``; where several externals stretch it (every muscle of
        the six-muscle leg has two) or ``stretches`` names none, the one that
        lengthens it most over a 0.5 s, 1 N pull from rest, the limb
        linearised with relaxed Hill muscles. The thesis's hip's names are
        :data:`~reflexlite.bodies.hip.HIP`.

        Returns
        -------
        Channels
            The body's channel names.

        Raises
        ------
        ValueError
            If a muscle has no antagonist (a one-muscle limb) or its limb no
            external muscle to stretch it with.
        """
        return _channels(self)

    def describe(self):
        """JSON-friendly summary of the parameters, for recording metadata.

        Returns
        -------
        dict
            The body's fields as nested dicts, lists and numbers;
            :meth:`from_dict` reads it back.
        """
        return asdict(self)

    @classmethod
    def from_dict(cls, data):
        """The body :meth:`describe` described (e.g. read back from a recording's metadata).

        Parameters
        ----------
        data : dict
            A description as :meth:`describe` returns it (or as JSON turns it
            into lists).

        Returns
        -------
        PlanarBody
            The body described.

        Raises
        ------
        ValueError
            If ``data`` is not such a description.
        """
        try:
            limbs = []
            for side, limb in data["limbs"]:
                chain = limb["chain"]
                segments = tuple(Segment(**seg) for seg in chain["segments"])
                joints = tuple(Joint(**{k: tuple(v) if isinstance(v, list) else v for k, v in j.items()})
                               for j in chain["joints"])

                def paths(pairs):
                    return tuple((name, MusclePath(tuple((f, tuple(pt)) for f, pt in path["points"])))
                                 for name, path in pairs)

                limbs.append((side, Limb(Chain(segments, joints), paths(limb["muscles"]),
                                         paths(limb["externals"]),
                                         tuple((e, tuple(t)) for e, t in limb["stretches"]),
                                         tuple(map(tuple, limb.get("antagonists", ()))),
                                         tuple(map(tuple, limb.get("labels", ()))),
                                         tuple(map(tuple, limb.get("reflex_stretchers", ()))))))
            return cls(tuple(limbs), gravity=data["gravity"], name=data["name"])
        except (KeyError, TypeError, ValueError) as exc:
            raise ValueError(f"not the description of a PlanarBody: {exc}") from None


@functools.lru_cache(maxsize=32)
def _channels(body):
    stretch = {}  # per limb, the static stretches, computed only if some muscle needs them
    antagonist, stretcher, label, limb_of, leg, external = {}, {}, {}, {}, [], []
    for side, limb in body.limbs:
        given = dict(limb.antagonists)
        arms = None
        for m in limb.muscle_names:
            name = side + m
            leg.append(name)
            if m not in given:
                if arms is None:
                    q = limb.chain.hanging_posture(body.gravity)
                    arms = {k: v / (np.linalg.norm(v) or 1.0) for k, v in limb.moment_arms(q).items()}
                others = [o for o in limb.muscle_names if o != m]
                if not others:
                    raise ValueError(f"limb {side!r}: muscle {m!r} has no antagonist "
                                     "(the limb has one muscle)")
                given[m] = min(others, key=lambda o: float(arms[m] @ arms[o]))
            antagonist[name] = side + given[m]
            candidates = limb.stretchers(m) or limb.external_names
            if not candidates:
                raise ValueError(f"limb {side!r} has no external muscle to stretch {m!r} with")
            if m in dict(limb.reflex_stretchers):
                candidates = [dict(limb.reflex_stretchers)[m]]
            elif len(candidates) > 1:
                if side not in stretch:
                    stretch[side] = _pulse_stretches(limb, body.gravity)
                candidates = [max(candidates, key=lambda e: stretch[side][e][m])]
            stretcher[name] = side + candidates[0]
        external += [side + e for e in limb.external_names]
        labels = dict(limb.labels)
        for m in limb.all_names:
            label[side + m] = labels.get(m, m)
            limb_of[side + m] = side
    names = Channels(tuple(leg), tuple(external), antagonist, stretcher, limb_of, label)
    return names


def _pulse_stretches(limb, gravity, duration=0.5):
    # {external: {muscle: dl}}: each leg muscle's lengthening (m) at the end of a 0.5 s, 1 N pull of
    # each external from the hanging posture, through the limb linearised there with every muscle a
    # relaxed Hill muscle (mass matrix; the stiffness of gravity, the joints and the muscles' passive
    # springs; the joints' damping). The body's own prediction
    # (reflexlite.expected.prediction.stretch_response) linearises at the relaxed rest posture with
    # the body's muscles instead; tests/test_bodies_leg.py checks they agree.
    chain = limb.chain
    q = chain.hanging_posture(gravity)
    hill = HillParams()
    hanging = limb.hanging_lengths(gravity)
    laws = [(limb.path(m), hill.bind(hanging[m])) for m in limb.all_names]

    def torque(x):  # gravity, the joints, and every muscle relaxed
        tau = chain.static_torques(x, gravity)
        for path, law in laws:
            tau = tau + law.force(0.0, path_length(path, chain, x), 0.0, (), 0) * moment_arms(path, chain, x)
        return tau

    stiffness = -jacobian(torque, q)
    mass, damping = chain.mass_matrix(q), np.diag([j.damping for j in chain.joints])
    arms = limb.moment_arms(q)
    out = {}
    for e in limb.external_names:
        dq, _ = pulse_response(mass, stiffness, damping, arms[e], duration, [duration])
        out[e] = {m: float(-arms[m] @ dq[0]) for m in limb.muscle_names}
    return out
