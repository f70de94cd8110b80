"""The thesis's two-leg hip: its parameters, its geometry and its channel names.

Coordinates
-----------
Each leg has its own planar frame with the hip hinge at the origin, ``x``
pointing forward and ``y`` up. The thigh is a rigid pendulum; its angle ``q``
is zero when it hangs straight down and positive for hip flexion (the knee
moves forward). A point fixed to the thigh is given in thigh coordinates
``(u, v)``: ``u`` forward of the thigh's long axis, ``v`` down along it, so at
``q = 0`` it sits at world ``(u, -v)``.

Every muscle is a straight line from an *origin* fixed in the world (a pelvis
point for the Quadriceps ``Q`` and the Biceps femoris ``B``, a world anchor
for the external muscles) to an *insertion* on the thigh. Its length is the
distance between the two, and its force ``F >= 0`` pulls them together, which
applies the hip torque ``F * r(q)`` with the moment arm ``r = -d(length)/dq``
(virtual work). The external muscles stand for the environment: ``E1`` in
front pulls the thigh forward and stretches the Biceps, ``E2`` behind pulls
it back and stretches the Quadriceps.

The hip is a :class:`~reflexlite.bodies.planar.PlanarBody` like any other
(:func:`hip_body`): one segment per leg, its inertia given about the hip, and
its paths one straight piece each, whose law is
:func:`~reflexlite.bodies.paths.hinge_law`. :data:`HIP` holds its channel
names in the thesis's order: motors ``M_RQ, M_RB, M_LQ, M_LB``; sensors the
four forces, then the four lengths.
"""

from __future__ import annotations

from dataclasses import dataclass, field, fields

import numpy as np

from .. import _validate as check
from .chain import Chain
from .limb import Limb
from .parts import PELVIS, Joint, Segment
from .paths import MusclePath, hinge_law
from .planar import PlanarBody

#: The leg muscles of one leg, in the thesis's order.
LEG_MUSCLES = ("Q", "B")
#: The external muscles of one leg (used only as stimuli and perturbations).
EXTERNAL_MUSCLES = ("E1", "E2")
#: Leg sides, right first as in the thesis's channel order.
SIDES = ("R", "L")
#: Which leg muscles each external muscle of the hip lengthens.
HIP_STRETCHES = {"E1": ("B",), "E2": ("Q",)}
#: Each leg muscle's antagonist.
HIP_ANTAGONISTS = {"Q": "B", "B": "Q"}
#: Readable names (the thesis's).
HIP_LABELS = {"Q": "Quadriceps Femoris", "B": "Biceps Femoris", "E1": "Ext1", "E2": "Ext2"}

# Every bad input raises ValueError, even a wrong type (the package's convention).
# ruff: noqa: TRY004


def _hanging(origin, insertion):
    # (length, dlength/dq) of a straight path with the leg hanging, q = 0
    return hinge_law(origin, insertion)(1.0, 0.0)


@dataclass(frozen=True)
class LegParams:  # dataclass fields: numpydoc ignore=PR02
    """Mechanical parameters of one leg (an immutable, validated record).

    The defaults give the thesis's magnitudes: leg-muscle lengths of 35 cm,
    and a 0.5 s twitch of activation 2 (a Hill force of 6 N isometric, 2 to 3 N
    while shortening, on an 8 cm moment arm)
    moving them by about 1.1 cm; the leg swings at 1 Hz and its oscillation
    falls below 1 mrad within about 8 s.

    Parameters
    ----------
    mass : float
        Thigh mass in kg.
    length : float
        Thigh length in m (used for the default inertia and for drawing).
    com_distance : float
        Distance from hip to the thigh's centre of mass in m.
    inertia : float or None
        Moment of inertia about the hip in kg m^2; ``None`` means a uniform
        rod, ``mass * length**2 / 3``.
    damping : float
        Viscous joint damping in N m s/rad.
    quadriceps_origin, biceps_origin : (float, float)
        Pelvis points (world, relative to the hip) in m. The Quadriceps lies in
        front of the hip (a flexor here), the Biceps femoris behind it.
    quadriceps_insertion, biceps_insertion : (float, float)
        Thigh points ``(u, v)`` in m.
    ext1_anchor, ext2_anchor : (float, float)
        World anchors of the external muscles. Ext1 is in front and pulls the
        thigh forward (stretching the Biceps); Ext2 is behind and pulls it back
        (stretching the Quadriceps).
    ext1_insertion, ext2_insertion : (float, float)
        Thigh points of the external muscles.
    """

    mass: float = 1.2
    length: float = 0.4
    com_distance: float = 0.2
    inertia: float | None = None
    damping: float = 0.03
    quadriceps_origin: tuple = (0.08, 0.10)
    quadriceps_insertion: tuple = (0.08, 0.25)
    biceps_origin: tuple = (-0.08, 0.10)
    biceps_insertion: tuple = (-0.08, 0.25)
    ext1_anchor: tuple = (0.45, -0.30)
    ext1_insertion: tuple = (0.0, 0.30)
    ext2_anchor: tuple = (-0.45, -0.30)
    ext2_insertion: tuple = (0.0, 0.30)

    def __post_init__(self):
        set_ = object.__setattr__
        set_(self, "mass", check.positive("mass", self.mass))
        set_(self, "length", check.positive("length", self.length))
        set_(self, "com_distance", check.non_negative("com_distance", self.com_distance))
        if self.inertia is not None:
            set_(self, "inertia", check.positive("inertia", self.inertia))
        set_(self, "damping", check.non_negative("damping", self.damping))
        for name, value in (("inertia", self.hip_inertia), ("mass * com_distance^2", self._parallel_axis)):
            if not np.isfinite(value):  # e.g. length=1e308: finite, but its square is not
                raise ValueError(f"{name} overflows ({value}) with mass {self.mass!r} kg, length "
                                 f"{self.length!r} m, com_distance {self.com_distance!r} m: too large")
        if self.hip_inertia < self._parallel_axis:
            raise ValueError(
                f"inertia {self.hip_inertia:.4g} kg m^2 is below mass * com_distance^2 = "
                f"{self._parallel_axis:.4g} (parallel-axis theorem)"
            )
        for f in fields(self):
            if f.name.endswith(("_origin", "_insertion", "_anchor")):
                set_(self, f.name, check.point(f.name, getattr(self, f.name)))
        for name in self.muscle_names():
            if _hanging(*self.attachments(name))[0] < 1e-6:
                raise ValueError(f"{name}: origin and insertion coincide at the hanging posture")
        rq = -_hanging(self.quadriceps_origin, self.quadriceps_insertion)[1]
        rb = -_hanging(self.biceps_origin, self.biceps_insertion)[1]
        if not rq * rb < 0.0:
            raise ValueError(
                "quadriceps_origin/biceps_origin: the Quadriceps and Biceps must lie on "
                f"opposite sides of the hip (moment arms {rq:.4g} m and {rb:.4g} m at q = 0)"
            )

    @staticmethod
    def muscle_names():
        """Names of this leg's muscles, leg muscles first.

        Returns
        -------
        tuple of str
            ``"Q"``, ``"B"``, then the external ``"E1"``, ``"E2"``.
        """
        return LEG_MUSCLES + EXTERNAL_MUSCLES

    def attachments(self, muscle):
        """The attachment points of one of this leg's muscles.

        Parameters
        ----------
        muscle : {"Q", "B", "E1", "E2"}
            The muscle.

        Returns
        -------
        origin, insertion : (float, float)
            The origin (a world point, or the external muscle's anchor) and the
            thigh point, in m.

        Raises
        ------
        ValueError
            If ``muscle`` is none of the four.
        """
        table = {
            "Q": (self.quadriceps_origin, self.quadriceps_insertion),
            "B": (self.biceps_origin, self.biceps_insertion),
            "E1": (self.ext1_anchor, self.ext1_insertion),
            "E2": (self.ext2_anchor, self.ext2_insertion),
        }
        try:
            return table[muscle]
        except KeyError:
            raise ValueError(
                f"muscle must be one of {list(table)}, got {muscle!r}"
            ) from None

    @property
    def hip_inertia(self):  # property: numpydoc ignore=RT01
        """Moment of inertia about the hip in kg m^2 (``inertia``, or the uniform rod's)."""
        # resolved here, not stored, so dataclasses.replace(leg, mass=...) stays consistent
        # products, not **: a float's ** raises OverflowError, a product gives inf (checked on construction)
        return self.mass * self.length * self.length / 3.0 if self.inertia is None else self.inertia

    @property
    def _parallel_axis(self):
        return self.mass * self.com_distance * self.com_distance

    @property
    def gravity_stiffness_per_g(self):  # property: numpydoc ignore=RT01
        """``mass * com_distance``: the gravity torque is ``g`` times this times ``sin q``."""
        return self.mass * self.com_distance


@dataclass(frozen=True)
class BodyParams:  # dataclass fields: numpydoc ignore=PR02
    """The whole hip: two legs on a fixed pelvis, under gravity.

    Parameters
    ----------
    right, left : LegParams
        The legs. They share no joint, so they interact only through the
        learner's view of the signals, as in the thesis's reduced model.
    gravity : float
        Gravitational acceleration in m/s^2 (0 is allowed, for tests).
    """

    right: LegParams = field(default_factory=LegParams)
    left: LegParams = field(default_factory=LegParams)
    gravity: float = 9.81

    def __post_init__(self):
        for side in ("right", "left"):
            if not isinstance(getattr(self, side), LegParams):
                raise ValueError(f"{side} must be a LegParams, got {getattr(self, side)!r}")
        object.__setattr__(self, "gravity", check.non_negative("gravity", self.gravity))

    @classmethod
    def from_dict(cls, data):
        """The record ``dataclasses.asdict`` gave (e.g. read back from a recording's metadata).

        Parameters
        ----------
        data : dict
            ``{"right": {...}, "left": {...}, "gravity": g}``, points as
            lists or tuples (as JSON turns them).

        Returns
        -------
        BodyParams

        Raises
        ------
        ValueError
            If ``data`` is not such a description.
        """
        try:
            legs = {side: LegParams(**{k: tuple(v) if isinstance(v, list) else v
                                       for k, v in data[side].items()})
                    for side in ("right", "left")}
            return cls(right=legs["right"], left=legs["left"], gravity=data.get("gravity", 9.81))
        except (KeyError, TypeError, AttributeError) as exc:
            raise ValueError(f"not the description of a BodyParams: {exc}") from None

    def leg(self, side):
        """The :class:`LegParams` of one side.

        Parameters
        ----------
        side : {"R", "L"}
            The side.

        Returns
        -------
        LegParams
            That leg.

        Raises
        ------
        ValueError
            If ``side`` is neither.
        """
        if side == "R":
            return self.right
        if side == "L":
            return self.left
        raise ValueError(f"side must be 'R' or 'L', got {side!r}")

    def small_angle_frequency(self, side="R"):
        """Angular frequency ``sqrt(m g c / I)`` (rad/s) of a leg with no muscle forces.

        Parameters
        ----------
        side : {"R", "L"}
            The leg.

        Returns
        -------
        float
            The small-angle frequency in rad/s.
        """
        leg = self.leg(side)
        return float(np.sqrt(self.gravity * leg.gravity_stiffness_per_g / leg.hip_inertia))


def hip_limb(leg=None):
    """One leg of the thesis's hip as a one-segment :class:`~reflexlite.bodies.limb.Limb`.

    Parameters
    ----------
    leg : LegParams, optional
        Defaults to ``LegParams()``.

    Returns
    -------
    Limb
        The thigh on the hip joint, muscles ``Q`` and ``B``, external
        stretchers ``E1`` and ``E2``.

    Raises
    ------
    ValueError
        If ``leg`` is not a ``LegParams``.
    """
    leg = LegParams() if leg is None else leg
    if not isinstance(leg, LegParams):
        raise ValueError(f"leg must be a LegParams, got {type(leg).__name__}")
    thigh = Segment("thigh", leg.length, leg.mass, leg.com_distance, joint_inertia=leg.hip_inertia)
    chain = Chain((thigh,), (Joint("hip", damping=leg.damping),))

    def path(muscle):
        origin, insertion = leg.attachments(muscle)
        return MusclePath(((PELVIS, origin), ("thigh", insertion)))

    return Limb(
        chain,
        muscles=tuple((m, path(m)) for m in LEG_MUSCLES),
        externals=tuple((m, path(m)) for m in EXTERNAL_MUSCLES),
        stretches=HIP_STRETCHES,
        antagonists=HIP_ANTAGONISTS,
        labels=HIP_LABELS,
    )


def hip_body(body=None):
    """The thesis's two-leg hip.

    Parameters
    ----------
    body : BodyParams, optional
        The hip's parameters (:class:`BodyParams`); defaults
        to ``BodyParams()``.

    Returns
    -------
    PlanarBody
        Named ``"hip"``: limbs ``R`` and ``L``, each a ``hip_limb``.

    Raises
    ------
    ValueError
        If ``body`` is not a ``BodyParams``.
    """
    body = BodyParams() if body is None else body
    if not isinstance(body, BodyParams):
        raise ValueError(f"body must be a BodyParams, got {type(body).__name__}")
    return PlanarBody(
        tuple((side, hip_limb(body.leg(side))) for side in SIDES), gravity=body.gravity, name="hip"
    )


#: The thesis's two-leg hip's channel names (the default body's).
HIP = hip_body().channels()
