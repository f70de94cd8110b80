"""reflexlite: reflex circuits that emerge from single muscle twitches.

A NumPy/SciPy reference implementation of F. Imtiaz, "Emergence of Reflexive
Behavior from Single Muscle Twitches", master thesis, ETH Zurich, 2011.
Everything a user needs is importable from here::

    import reflexlite as rl

    result = rl.experiment_1(seed=0)  # learn, check, test the reflexes
    print(result.learner.table("Q"), result.correct)

Packages, by role (the README's Layout table has every module):

- :mod:`reflexlite.bodies` -- planar bodies: chains of segments on hinges with
  muscle paths; the thesis's two-leg hip (:mod:`reflexlite.bodies.hip`) and the
  six-muscle leg;
- :mod:`reflexlite.channels` -- a body's muscle, motor and sensor names;
- :mod:`reflexlite.muscles` -- the Hill muscle (eq. 1), the ECCEROBOT actuator
  (eqs. 2-5), a physiological muscle, and what every muscle law provides;
- :mod:`reflexlite.model` -- a body with its muscles as one ODE model (its
  equations: :mod:`reflexlite.model.ode`);
- :mod:`reflexlite.simulation` -- schedules, SciPy's integrators, the driver;
- :mod:`reflexlite.recording` -- sampled signals and their NPZ/CSV files;
- :mod:`reflexlite.protocol` -- the learning stage and the reflex test's stimulus;
- :mod:`reflexlite.learning` -- the connectivity learner and its rules (eqs. 6-9);
- :mod:`reflexlite.expected` -- which signs the learner should find, and the check;
- :mod:`reflexlite.reflex` -- the reflex controller (eq. 10);
- :mod:`reflexlite.experiments` -- Experiments 1-3 end to end;
- :mod:`reflexlite.sweep`, :mod:`reflexlite.studies`, ``reflexlite.figures``, ``reflexlite.cli`` --
  parameter sweeps, the book's many-seed studies, the thesis's figures and the
  command line (imported on use).
"""

from ._version import __version__
from .bodies import HIP, BodyParams, LegParams
from .channels import Channels
from .expected import ConnectivityCheck, ExpectedTable, predict, thesis_table
from .experiments import (
    ExperimentConfig,
    ExperimentResult,
    ReflexTest,
    experiment_1,
    experiment_2,
    experiment_3,
    reflex_test,
    run_experiment,
)
from .learning.learner import ConnectivityLearner
from .model import BodyModel
from .muscles import EccerobotParams, HillParams, PhysiologicalParams, muscle_params
from .protocol import ProtocolParams, ProtocolPlan, learning_schedule, reflex_stimulus
from .recording import Recording, load_recording
from .reflex import ReflexController
from .simulation import Schedule, simulate

__all__ = [
    "HIP",
    "BodyModel",
    "BodyParams",
    "Channels",
    "ConnectivityCheck",
    "ConnectivityLearner",
    "ExpectedTable",
    "EccerobotParams",
    "ExperimentConfig",
    "ExperimentResult",
    "HillParams",
    "LegParams",
    "PhysiologicalParams",
    "ProtocolParams",
    "ProtocolPlan",
    "Recording",
    "ReflexController",
    "ReflexTest",
    "Schedule",
    "__version__",
    "experiment_1",
    "experiment_2",
    "experiment_3",
    "learning_schedule",
    "load_recording",
    "muscle_params",
    "predict",
    "reflex_stimulus",
    "reflex_test",
    "run_experiment",
    "simulate",
    "thesis_table",
]
