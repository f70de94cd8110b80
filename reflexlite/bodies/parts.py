"""The parts of a chain: rigid segments and the hinges between them (immutable, validated records).

Conventions (frames, angles, segment coordinates): :mod:`reflexlite.bodies.chain`.
"""

from __future__ import annotations

from dataclasses import dataclass

from .. import _validate as check

#: Name of the frame fixed to the pelvis (the world: the pelvis does not move).
PELVIS = "pelvis"


def _relu(x):
    # max(x, 0) with operators only, for floats and arrays alike
    return 0.5 * (x + abs(x))


@dataclass(frozen=True)
class Segment:  # dataclass fields: numpydoc ignore=PR02
    """One rigid segment of a chain (an immutable, validated record).

    Parameters
    ----------
    name : str
        Frame name of the segment (``"thigh"``, ``"shank"``), used by muscle
        attachment points.
    length : float
        Distance from its proximal joint to its distal end (the next joint), m.
    mass : float
        Mass in kg.
    com : float
        Distance of the centre of mass from the proximal joint along the long axis, m.
    inertia : float or None
        Moment of inertia about the centre of mass in kg m^2; ``None`` means a
        uniform rod's, ``mass * length**2 / 12``.
    joint_inertia : float or None
        Instead of ``inertia``: the moment of inertia about the proximal
        joint (what :class:`reflexlite.bodies.hip.LegParams` gives for the thigh),
        at least ``mass * com**2``. Given this way it enters the equations
        exactly as given (the thesis hip's right-hand side, bit for bit).
    """

    name: str
    length: float
    mass: float
    com: float
    inertia: float | None = None
    joint_inertia: float | None = None

    def __post_init__(self):
        set_ = object.__setattr__
        if not isinstance(self.name, str) or not self.name or self.name == PELVIS:
            raise ValueError(f"name must be a non-empty string other than {PELVIS!r}, got {self.name!r}")
        set_(self, "length", check.positive(f"{self.name}.length", self.length))
        set_(self, "mass", check.positive(f"{self.name}.mass", self.mass))
        set_(self, "com", check.non_negative(f"{self.name}.com", self.com))
        if self.inertia is not None:
            set_(self, "inertia", check.non_negative(f"{self.name}.inertia", self.inertia))
        if self.joint_inertia is not None:
            if self.inertia is not None:
                raise ValueError(f"{self.name}: give inertia (about the centre of mass) or joint_inertia, "
                                 "not both")
            set_(self, "joint_inertia", check.positive(f"{self.name}.joint_inertia", self.joint_inertia))
            if self.joint_inertia < self.mass * self.com**2:
                raise ValueError(f"{self.name}.joint_inertia {self.joint_inertia:.4g} kg m^2 is below "
                                 f"mass * com^2 = {self.mass * self.com**2:.4g} (parallel-axis theorem)")

    @property
    def com_inertia(self):  # property: numpydoc ignore=RT01
        """Moment of inertia about the centre of mass in kg m^2 (``inertia`` or the uniform rod's)."""
        if self.joint_inertia is not None:
            return self.joint_inertia - self.mass * self.com**2
        return self.mass * self.length**2 / 12.0 if self.inertia is None else self.inertia

    @property
    def own_joint_inertia(self):  # property: numpydoc ignore=RT01
        """Moment of inertia about the proximal joint in kg m^2 (the segment alone)."""
        if self.joint_inertia is not None:
            return self.joint_inertia
        return self.com_inertia + self.mass * self.com**2


@dataclass(frozen=True)
class Joint:  # dataclass fields: numpydoc ignore=PR02
    """One hinge and its passive torques (an immutable, validated record).

    Parameters
    ----------
    name : str
        ``"hip"``, ``"knee"``, ...
    damping : float
        Viscous damping in N m s/rad.
    stiffness : float
        Linear spring in N m/rad (0: none).
    rest_angle : float
        Angle in rad at which the spring is relaxed.
    limits : (float, float) or None
        ``(lo, hi)`` in rad, ``lo < hi``; ``None``: no limits.
    limit_stiffness : float
        ``k_lim`` of the smooth limits in N m/rad^2 (see the module docstring).
    """

    name: str
    damping: float = 0.0
    stiffness: float = 0.0
    rest_angle: float = 0.0
    limits: tuple | None = None
    limit_stiffness: float = 500.0

    def __post_init__(self):
        set_ = object.__setattr__
        if not isinstance(self.name, str) or not self.name:
            raise ValueError(f"name must be a non-empty string, got {self.name!r}")
        set_(self, "damping", check.non_negative(f"{self.name}.damping", self.damping))
        set_(self, "stiffness", check.non_negative(f"{self.name}.stiffness", self.stiffness))
        set_(self, "rest_angle", check.finite(f"{self.name}.rest_angle", self.rest_angle))
        set_(self, "limit_stiffness", check.positive(f"{self.name}.limit_stiffness", self.limit_stiffness))
        if self.limits is not None:
            lo, hi = check.point(f"{self.name}.limits", self.limits)
            if not lo < hi:
                raise ValueError(f"{self.name}.limits must be (lo, hi) with lo < hi, got {self.limits!r}")
            set_(self, "limits", (lo, hi))

    def torque_law(self):
        """The passive torque of the joint: damping, spring and limits.

        Returns
        -------
        callable
            ``tau(q, dq)`` in N m from the joint angle (rad) and speed (rad/s),
            floats or arrays.
        """
        b, k, q0 = self.damping, self.stiffness, self.rest_angle
        if self.limits is None:
            return lambda q, dq: -b * dq - k * (q - q0)
        lo, hi = self.limits
        kl = self.limit_stiffness

        def torque(q, dq):
            over, under = _relu(q - hi), _relu(lo - q)
            return -b * dq - k * (q - q0) - kl * over * over + kl * under * under

        return torque

    def potential_energy(self, q):
        """Energy in the spring and the limits.

        Parameters
        ----------
        q : float or ndarray
            Joint angle (rad).

        Returns
        -------
        float or ndarray
            The energy in J, of the shape of ``q``.
        """
        energy = 0.5 * self.stiffness * (q - self.rest_angle) ** 2
        if self.limits is not None:
            lo, hi = self.limits
            energy = energy + self.limit_stiffness / 3.0 * (_relu(q - hi) ** 3 + _relu(lo - q) ** 3)
        return energy
