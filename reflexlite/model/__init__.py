"""Models: a body and its muscles, as one object with a state and a right-hand side.

:class:`BodyModel` joins a planar body (a :class:`~reflexlite.bodies.PlanarBody`:
limbs of rigid segments on hinges, with muscle paths) with a muscle model for
the limbs' own muscles (Hill, ECCEROBOT, ...) and one for the external
muscles (always Hill: they stand for the environment, not the robot). It
knows the layout of the ODE state, builds the right-hand side for a fixed set
of activations, for the whole body or limb by limb, and turns states into
sensor channels. :class:`HipModel` is the thesis's two-leg hip, built from a
:class:`~reflexlite.bodies.hip.BodyParams` as it always was. Simulating is a
separate function, :func:`reflexlite.simulation.simulate`; the integrators see only a
right-hand side ``f(t, y)``, never the model. The package holds one class a
module: ``body_model`` (:class:`BodyModel`, with its sensors, static torques
and equilibria in ``_readouts``) and ``hip_model`` (:class:`HipModel`,
:data:`SENSOR_NAMES`, :data:`MOTOR_NAMES`).

State layout: every limb's joint angles and speeds first, limb by limb
(``q_R, dq_R, q_L, dq_L`` for the hip; ``q_Rhip, q_Rknee, dq_Rhip, dq_Rknee,
q_Lhip, ...`` for chains of more than one joint), then the internal states
of every muscle that has them, limb by limb in the limb's muscle order
(``phi_RQ, w_RQ, ...`` for ECCEROBOT actuators). A limb's own state is its
part of that, ``[q, dq, its muscles' states]``: the limbs share nothing but
gravity, so each limb is an ODE of its own (:meth:`BodyModel.limb_rhs`), and
:attr:`BodyModel.limb_states` says where each sits in the body's state.

The right-hand side
-------------------
:meth:`BodyModel.rhs` is ordinary Python built once per set of activations:
for every limb, the in-place step of :meth:`~reflexlite.bodies.limb.Limb.rhs_step`
(a closure over scalar constants: the joint angles to the muscles' path
lengths and moment arms, the muscle laws' kernels to their forces, the
torques to accelerations) bound to the limb's positions in the body's state.
Python floats and no NumPy inside: with a dozen states, scalar arithmetic is
several times faster than small-array NumPy. Every law is written once, in
:mod:`reflexlite.bodies` and :mod:`reflexlite.muscles`; the model only
assembles them. For the thesis's hip the arithmetic is, operation for
operation, that of the hip model before the bodies were general
(``tests/test_model_hip.py`` compares them bit for bit).

Adding a muscle model (the extension point). A muscle model is a parameter
record registered in :data:`reflexlite.muscles.MUSCLE_MODELS` whose
``bind(hanging_length)`` returns the law of one muscle on one path (the
record decides the rest length from the path's length at the limb's hanging
posture, :meth:`~reflexlite.bodies.limb.Limb.hanging_lengths`). The law
provides:

- ``state_names``: names of its own ODE states (``()`` for none; the model
  appends them to the state as ``{name}_{muscle}``, e.g. ``phi_RQ``), and
  ``n_states``, their number;
- ``initial_state()``: their values at rest;
- ``kernel(activation, offset) -> k``: for a fixed activation, a function
  ``k(length, speed, y, dy) -> force`` that returns the tension (N) from the
  path length (m), its lengthening speed (m/s) and its states
  ``y[offset:offset + n]``, and writes their derivatives into
  ``dy[offset:offset + n]`` (``y`` and ``dy`` are Python lists);
- ``force(activation, length, speed, y, offset)``: the same tension on
  arrays of samples (for the sensors);
- ``elastic_energy(length)``: energy stored in it (0 if not tracked);
- optionally ``held_state(activation)``: its states when held still under
  a constant activation, for :meth:`BodyModel.static_torque` and
  :meth:`BodyModel.equilibrium` (default ``initial_state()``; a muscle whose
  activation is a state returns it).

A muscle with first-order activation dynamics, for example, declares
``state_names = ("act",)`` and its kernel writes ``dy[offset] = (u - act) /
tau``; nothing else changes: the state layout, the sensors and the
integrators follow from ``state_names`` (``tests/test_model.py`` plugs in
such a muscle). A new body is a :class:`~reflexlite.bodies.PlanarBody`; the
muscle kernels and the integrators stay as they are.
"""

from .body_model import BodyModel

__all__ = ["BodyModel"]
