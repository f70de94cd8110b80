"""reflexlite: reflex circuits that emerge from single muscle twitches.

A NumPy/SciPy reference implementation of F. Imtiaz, "Emergence of Reflexive
Behavior from Single Muscle Twitches", master thesis, ETH Zurich, 2011.
Everything a user needs is importable from here::

    import reflexlite as rl

    result = rl.experiment_1(seed=0)  # learn, check, test the reflexes
    print(result.learner.table("Q"), result.correct)

Modules, by role:

- :mod:`reflexlite.bodies.hip` -- the planar two-leg hip and its muscle geometry;
- :mod:`reflexlite.channels` -- its muscle, motor and sensor names and which stretches which;
- :mod:`reflexlite.muscles` -- the Hill muscle, the ECCEROBOT actuator, a physiological muscle;
- :mod:`reflexlite.bodies` -- any planar body: chains, muscle paths, limbs, the hip and the leg;
- :mod:`reflexlite.model` -- body plus muscles as one ODE model;
- :mod:`reflexlite.simulation.schedule` -- piecewise-constant activations;
- :mod:`reflexlite.simulation.integrators` -- SciPy's ODE solvers, a table by name;
- :mod:`reflexlite.simulation.simulate` -- the segment-wise driver and sampler;
- :mod:`reflexlite.recording` -- sampled signals and their NPZ/CSV files;
- :mod:`reflexlite.protocol` -- the single-muscle-twitch protocol;
- :mod:`reflexlite.learning.learner` -- the connectivity learner (eqs 6-9);
- :mod:`reflexlite.expected.thesis` -- the thesis's expected signs and the check;
- :mod:`reflexlite.reflex` -- the reflex controller (eq. 10);
- :mod:`reflexlite.experiments.config` -- an experiment's settings;
- :mod:`reflexlite.experiments.run` -- Experiments 1-3 end to end;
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
