"""Models: a body and its muscles, as one object with a state and a right-hand side.

- :mod:`~reflexlite.model.body_model` -- :class:`~reflexlite.model.body_model.BodyModel`: a planar body
  (:mod:`reflexlite.bodies`) with a muscle model for its own muscles and one
  for the external muscles (always Hill: they stand for the environment),
  its state layout, its right-hand side for a set of activations, its sensor
  channels, energy and equilibria (computed in ``_readouts``);
- :mod:`~reflexlite.model.ode` -- the body's ODE: the state, the equations of
  motion with muscles, and the right-hand side ``y' = f(t, y)`` built from
  the bodies' and muscles' laws.

Simulating is a separate function, :func:`reflexlite.simulation.simulate`;
the integrators see only a right-hand side ``f(t, y)``, never the model. A
new body is a :class:`~reflexlite.bodies.planar.PlanarBody`, a new muscle model a
:class:`~reflexlite.muscles.law.MuscleLaw`: the model and the ODE stay as they are.
"""

from .body_model import BodyModel

__all__ = ["BodyModel"]
