"""Experiments 1, 2 and 3 of the thesis, end to end.

- :mod:`~reflexlite.experiments.config` -- ``ExperimentConfig``, every setting but the seed;
- :mod:`~reflexlite.experiments.run` -- ``run_experiment`` and ``experiment_1`` to ``_3``;
- :mod:`~reflexlite.experiments.reflex_test` -- the reflex test (``ReflexParams``, ``ReflexTest``);
- :mod:`~reflexlite.experiments.outputs` -- an experiment's output directory, all or nothing.
"""

from .config import ExperimentConfig
from .reflex_test import ReflexParams, ReflexTest, loop_growth, reflex_test
from .run import (
    EXPERIMENT_MUSCLES,
    EXPERIMENTS,
    TWITCHES_PER_MUSCLE,
    ExperimentResult,
    experiment_1,
    experiment_2,
    experiment_3,
    learning_stage,
    run_experiment,
)

__all__ = [
    "EXPERIMENTS",
    "EXPERIMENT_MUSCLES",
    "TWITCHES_PER_MUSCLE",
    "ExperimentConfig",
    "ExperimentResult",
    "ReflexParams",
    "ReflexTest",
    "experiment_1",
    "experiment_2",
    "experiment_3",
    "learning_stage",
    "loop_growth",
    "reflex_test",
    "run_experiment",
]
