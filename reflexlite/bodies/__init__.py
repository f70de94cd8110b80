"""Planar bodies: serial chains of rigid segments with muscle paths, limb by limb.

- :mod:`~reflexlite.bodies.parts` -- segments and hinges (mass properties,
  damping, springs, smooth limits);
- :mod:`~reflexlite.bodies.kinematics` -- a chain's coordinates and the frames
  of its segments (its geometry);
- :mod:`~reflexlite.bodies.chain` -- one limb's rigid-body mechanics (the
  equations of motion, derived there) in NumPy;
- :mod:`~reflexlite.bodies.energy` -- a chain's energies and statics (the
  hanging posture);
- :mod:`~reflexlite.bodies.scalar` -- the chain's laws on floats, for the
  right-hand side;
- :mod:`~reflexlite.bodies.linear` -- a chain linearised about a posture: its
  stiffness by central differences and its exact response to a force pulse;
- :mod:`~reflexlite.bodies.paths` -- muscle paths through via points, their
  lengths and moment arms;
- :mod:`~reflexlite.bodies.limb` -- a chain with its muscles and external
  muscles: an independent subsystem;
- :mod:`~reflexlite.bodies.planar` -- limbs by side on a fixed pelvis, and the
  body's channel names;
- :mod:`~reflexlite.bodies.hip` -- the thesis's hip (one segment per leg): its
  parameters, geometry and channel names;
- :mod:`~reflexlite.bodies.leg` -- the six-muscle leg (thigh, shank, hip, knee).

A body becomes an ODE in :mod:`reflexlite.model` (its muscles bound to a
muscle model); :mod:`reflexlite.expected` predicts from it the signs the
learner will find. :data:`BODIES` names the bodies the command line knows
(``--body``), and :func:`make_body` turns a name, the hip's parameters or a
body into a :class:`~reflexlite.bodies.planar.PlanarBody`.
"""

from .chain import Chain
from .hip import HIP, BodyParams, LegParams, hip_body, hip_limb
from .kinematics import frames
from .leg import leg_body, leg_limb
from .limb import Limb
from .parts import PELVIS, Joint, Segment
from .paths import MusclePath, lengthening_speed, moment_arms, path_law, path_length
from .planar import PlanarBody

#: Bodies by name (the CLI's ``--body``).
BODIES = {"hip": hip_body, "leg": leg_body}


def make_body(body):
    """The planar body a body is given as: a name, the hip's parameters or the body itself.

    Parameters
    ----------
    body : str, BodyParams or PlanarBody
        A name of :data:`BODIES`, a :class:`~reflexlite.bodies.hip.BodyParams`
        (the thesis's hip with those mechanics) or a ``PlanarBody``.

    Returns
    -------
    PlanarBody
        ``body`` itself, or a new one.

    Raises
    ------
    ValueError
        If ``body`` is an unknown name or of another type.
    """
    if isinstance(body, PlanarBody):
        return body
    if isinstance(body, BodyParams):
        return hip_body(body)
    if isinstance(body, str) and body in BODIES:
        return BODIES[body]()
    if isinstance(body, str):
        raise ValueError(f"body must be one of {', '.join(BODIES)}, got {body!r}")
    raise ValueError(f"body must be a body name ({', '.join(BODIES)}), a BodyParams or a PlanarBody, "
                     f"got {type(body).__name__}")


__all__ = [
    "BODIES",
    "HIP",
    "BodyParams",
    "LegParams",
    "make_body",
    "PELVIS",
    "Chain",
    "Joint",
    "Limb",
    "MusclePath",
    "PlanarBody",
    "Segment",
    "frames",
    "hip_body",
    "hip_limb",
    "leg_body",
    "leg_limb",
    "lengthening_speed",
    "moment_arms",
    "path_law",
    "path_length",
]
