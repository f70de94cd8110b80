"""reflexlite: reflex circuits that emerge from single muscle twitches.

A NumPy/SciPy reference implementation of F. Imtiaz, "Emergence of Reflexive
Behavior from Single Muscle Twitches", master thesis, ETH Zurich, 2011.

Modules, by role:

- :mod:`reflexlite.body` -- the planar two-leg hip and its muscle geometry;
- :mod:`reflexlite.muscles` -- the Hill muscle and the ECCEROBOT actuator;
- :mod:`reflexlite.model` -- body plus muscles as one ODE model;
- :mod:`reflexlite.schedule` -- piecewise-constant activations;
- :mod:`reflexlite.simulate` -- the ODE driver over :func:`scipy.integrate.solve_ivp`;
- :mod:`reflexlite.recording` -- sampled signals and their NPZ/CSV formats.
"""

from .body import BodyParams, LegParams, lengthening_speed, moment_arm, path_length
from .model import MOTOR_NAMES, SENSOR_NAMES, HipModel
from .muscles import EccerobotParams, HillParams, muscle_params
from .recording import Recording, load_recording
from .schedule import ACTUATORS, EXTERNAL_ACTUATORS, LEG_ACTUATORS, Schedule
from .simulate import simulate

__version__ = "0.1.0"

__all__ = [
    "ACTUATORS",
    "EXTERNAL_ACTUATORS",
    "LEG_ACTUATORS",
    "MOTOR_NAMES",
    "SENSOR_NAMES",
    "BodyParams",
    "EccerobotParams",
    "HillParams",
    "HipModel",
    "LegParams",
    "Recording",
    "Schedule",
    "lengthening_speed",
    "load_recording",
    "moment_arm",
    "muscle_params",
    "path_length",
    "simulate",
]
