"""ODE integrators for :func:`reflexlite.simulation.simulate`: a table from method name to function.

Every entry of :data:`METHODS` has the signature
``integrate(f, a, b, y, t_eval, rtol, atol) -> (states, nfev)``: it integrates
``dy/dt = f(t, y)`` on ``[a, b]`` from ``y`` and returns the states at
``t_eval`` (shape ``(n, len(t_eval))``) and its number of right-hand-side
evaluations. It sees the right-hand side only, never the model, in the
manner of :mod:`scipy.integrate`. An entry whose ``copies_result`` is true
copies ``f``'s result before it calls ``f`` again, so ``f`` may return one
buffer it overwrites (the driver then asks the model for such an ``f``). One driver a file:

- :mod:`~reflexlite.simulation.integrators.odeint` -- ``"odeint"``, ODEPACK's LSODA
  through :func:`scipy.integrate.odeint` (the default; the fastest);
- :mod:`~reflexlite.simulation.integrators.solve_ivp` -- the six methods of
  :func:`scipy.integrate.solve_ivp`.
"""

from . import odeint, solve_ivp

#: Integrator functions by method name.
METHODS = {"odeint": odeint.integrate, **{m: solve_ivp.integrator(m) for m in solve_ivp.METHODS}}

__all__ = ["METHODS"]
