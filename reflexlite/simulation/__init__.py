"""Simulating a body: schedules of activations, SciPy's integrators, the segment-wise driver.

- :mod:`~reflexlite.simulation.schedule` -- ``Schedule``, piecewise-constant activations;
- :mod:`~reflexlite.simulation.integrators` -- SciPy's ODE solvers, a table by name;
- :mod:`~reflexlite.simulation.simulate` -- ``simulate``, the driver and sampler (its loops in
  ``_driver``).
"""

from .integrators import METHODS
from .schedule import Schedule
from .simulate import DEFAULTS, reporting_progress, simulate

__all__ = ["DEFAULTS", "METHODS", "Schedule", "reporting_progress", "simulate"]
