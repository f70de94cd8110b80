"""Planar bodies: serial chains of rigid segments with muscle paths, limb by limb.

- :mod:`~reflexlite.bodies.parts` -- segments and hinges (mass properties,
  damping, springs, smooth limits);
- :mod:`~reflexlite.bodies.kinematics` -- a chain's coordinates and the frames
  of its segments (its geometry);
- :mod:`~reflexlite.bodies.chain` -- one limb's rigid-body mechanics (the
  equations of motion, derived there) in NumPy;
- :mod:`~reflexlite.bodies.energy` -- a chain's energies and statics (the
  hanging posture);
- :mod:`~reflexlite.bodies.scalar` -- the same on floats, for the right-hand side;
- :mod:`~reflexlite.bodies.paths` -- muscle paths through via points, their
  lengths and moment arms;
- :mod:`~reflexlite.bodies.limb` -- a chain with its muscles: an independent
  subsystem with its own state and right-hand side;
- :mod:`~reflexlite.bodies.assembly` -- that right-hand side assembled from the
  laws, specialised by the number of joints;
- :mod:`~reflexlite.bodies.planar` -- limbs by side on a fixed pelvis;
- :mod:`~reflexlite.bodies.hip` -- the thesis's hip (one segment per leg);
- :mod:`~reflexlite.bodies.leg` -- the six-muscle leg (thigh, shank, hip, knee).

:mod:`reflexlite.expected` predicts, from a body, the signs the learner
will find.

Wiring a body into the model and the simulator (issue 13, phase 2)
------------------------------------------------------------------
Nothing here is used by :class:`~reflexlite.model.body_model.HipModel` or
:func:`~reflexlite.simulation.simulate` yet. The plan:

*Model.* A ``BodyModel(body, muscle, external)`` (a :class:`PlanarBody`
and two muscle records) replaces the per-leg assembly of
:meth:`BodyModel.rhs`. Per limb it binds every law with
``params.bind(limb.hanging_lengths(gravity)[m])`` (exactly
:func:`reflexlite.expected.bound_laws`) at offsets local to the limb,
whose state is ``[q_1..q_n, dq_1..dq_n, muscle states in limb.all_names
order]``, and builds :meth:`Limb.rhs` with the laws' kernels (the kernel
protocol of :mod:`reflexlite.model` unchanged). The global state keeps
today's layout (all limbs' angles and speeds first, then every muscle's own
states), so ``state_names``, ``extra=("kinematics",)`` and saved states do
not change for the hip; the model exposes, per side, the index array of its
limb's state in the global one (gather and scatter). Joint names: ``q_R`` and
``dq_R`` for a one-joint limb (the hip, as today), ``q_Rhip``, ``q_Rknee``,
``dq_Rhip``, ... for longer chains. ``BodyModel(BodyParams, ...)`` becomes
``BodyModel(hip_body(BodyParams), ...)`` with its constructor, ``body``,
``describe()`` and pickling kept. A one-joint limb's right-hand side is
:class:`BodyModel`'s bit for bit (``tests/test_bodies_hip.py``), and the
hip's sensors use :func:`reflexlite.bodies.hip.path_law`, the function the
chain's pelvis-to-thigh paths call, so with the hip integrated as one state
every recording stays bit-identical. Keep :meth:`BodyModel.equilibrium`'s
Brent root for one-joint limbs (the rest state, bit for bit); chains use
:func:`reflexlite.expected.rest_posture`. Energy:
:meth:`Chain.kinetic_energy` + :meth:`Chain.potential_energy` + the laws'
``elastic_energy``.

*Simulator.* :func:`~reflexlite.simulation.simulate` gains ``limbs="joint" |
"separate"``. Separate: each limb gets its own segment boundaries (the
schedule's breaks where one of *its* actuators changes) and is integrated
alone on its slice of the state, so a quiet leg runs through the other leg's
twitches in long steps and is never restarted by them; samples and
``read_with`` are the common grid's. Closed loop (the 4 s reflex test)
stays joint. Measured with ``benchmarks/leg_preview.py``, a prototype of
the separate driver (1270 s, the leg with Hill muscles, loaded machine):
separate 1.3-2.0 ms per simulated second, 0.13-0.25x the MuJoCo leg's
stepping (5.7-10.5 ms); joint 2.1-3.4 ms, 0.21-0.41x. With ECCEROBOT
actuators, whose stiff drive trains LSODA's Jacobians couple across the
legs when they share a state: separate 0.31x, joint 0.95x. Default:
separate for chains of more than one joint, joint for the hip (bit-identical
to today; re-measure separate on it: the issue 12 note in
:mod:`reflexlite.simulation.integrators.odeint` found it slower there).

*Channels.* Motor, sensor and actuator names come from the model:
``body.leg_actuators()`` (motors ``M_X``, sensors ``F_X`` then ``L_X``),
``body.external_actuators()``, ``body.actuators()`` (the schedule's
columns). For the hip these are :data:`reflexlite.bodies.hip.ACTUATORS`,
:data:`reflexlite.bodies.hip.MOTOR_NAMES` and :data:`~reflexlite.bodies.hip.SENSOR_NAMES`
(tested), which stay as the hip's defaults; code that uses them asks the
model instead. Split a name with :meth:`PlanarBody.split` (a look-up, not
slicing).

*Schedule and protocol.* :class:`~reflexlite.simulation.schedule.Schedule` takes its
actuator names (default the hip's); :func:`~reflexlite.protocol.learning_schedule`
takes the body's leg and external actuators and draws from them as today,
so the hip's draws do not change (``benchmarks/leg_protocol.py`` is the
prototype). Perturbations draw among the body's externals (eight on the leg).

*Expected connectivity.* :func:`~reflexlite.expected.thesis.check_connectivity`
compares against :func:`reflexlite.expected.predict` for the run's body and
muscle model, counting outside the "either" entries
(:meth:`~reflexlite.expected.Prediction.compare`); for the hip the
prediction is :func:`~reflexlite.expected.thesis.expected_signs` (tested for Hill
and ECCEROBOT, linear and simulated twitch). ``connectivity.json`` stores
the prediction's ``signs``, ``either``, ``response``, ``short_pulse`` and
``settings`` with the comparison, and the comparison at the learner's own
lags (``predict(..., lag=learner.best_lag_)``), which accounts for entries
the learner read on the swing back.

*Reflex tests.* The stretching external is data:
``body.limb(side).stretchers(muscle)`` (the hip: E2 stretches Q, E1 stretches
B, as :func:`~reflexlite.protocol.reflex_stimulus` hard-codes today); on the
leg every muscle has two (:data:`~reflexlite.bodies.leg.LEG_STRETCHES`):
choose the one with the largest stretch of it
(:func:`reflexlite.expected.stretch_response`). The controller returns one
command per leg actuator.

*CLI, sweeps, book.* ``--body {hip,leg}`` selects :data:`BODIES`;
``ExperimentConfig.body`` carries the name into sweeps and caches, and the
recording's metadata holds ``body.describe()``. The book page "A knee and two
-joint muscles" draws the leg from :meth:`Chain.joint_positions` and
:func:`~reflexlite.bodies.paths.point_positions`, and shows the predicted
table, its short-pulse counterpart (on the default leg they differ on 8 of
each leg's 36 length entries: every pairing of a one-joint hip muscle with a
two-joint muscle), the learned Q, the morphology-change figure and the
reflex response.
"""

from .chain import PELVIS, Chain, Joint, Segment
from .hip import HIP, BodyParams, LegParams, hip_body, hip_limb
from .kinematics import frames
from .leg import leg_body, leg_limb
from .limb import Limb
from .paths import MusclePath, lengthening_speed, moment_arms, path_law, path_length
from .planar import PlanarBody

#: Bodies by name (the CLI's ``--body``).
BODIES = {"hip": hip_body, "leg": leg_body}


def make_body(body):
    """The :class:`PlanarBody` a body is given as: a name, the hip's parameters or the body itself.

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
