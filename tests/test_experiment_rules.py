"""ExperimentConfig's rule and muscle override; the reflex test with the physiological muscle."""

from dataclasses import replace

import numpy as np
import pytest

from reflexlite.experiments import (
    EXPERIMENT_MUSCLES,
    ExperimentConfig,
    experiment_1,
    experiment_3,
    loop_growth,
)
from reflexlite.learning import HebbianRule
from reflexlite.muscles import PhysiologicalParams


def test_rule_and_its_defaults():
    assert ExperimentConfig().rule == "thesis"
    with pytest.raises(ValueError, match="rule"):
        ExperimentConfig(rule="oja")
    # a threshold is checked by the rule's own criterion: |Q| cuts may exceed 1, eq. 8's T may not
    assert ExperimentConfig(rule="differential", threshold=1.5).threshold == 1.5
    with pytest.raises(ValueError, match="threshold"):
        ExperimentConfig(threshold=1.5)
    with pytest.raises(ValueError, match="max_lag"):
        ExperimentConfig(max_lag=-1)
    # None: the rule's defaults, also after replace() swaps the rule
    config = replace(ExperimentConfig(), rule="differential")
    assert config.threshold is None and config.learner().threshold is None


def test_learner_seeds_the_hebbian_rule_from_the_experiment_seed():
    learner = ExperimentConfig(rule="hebbian").learner(7)
    assert isinstance(learner.rule, HebbianRule) and learner.rule.seed == 7
    assert ExperimentConfig(rule="differential").learner(7, threshold=0.3).get_params()["threshold"] == 0.3


def test_muscle_override():
    assert EXPERIMENT_MUSCLES == {"experiment_1": "hill", "experiment_2": "hill", "experiment_3": "eccerobot"}
    with pytest.raises(ValueError, match="muscle"):
        ExperimentConfig(muscle="mujoco")
    with pytest.raises(ValueError, match="muscle_params"):
        ExperimentConfig(muscle="hill", muscle_params=PhysiologicalParams())
    result = experiment_3(seed=1, muscle="physiological", test_reflexes=False)
    d = result.to_dict()
    assert (d["muscle"], d["experiment_muscle"], d["muscle_override"]) == ("physiological", "eccerobot",
                                                                          "physiological")
    assert result.recording.metadata["model"]["muscle_model"] == "physiological"


@pytest.mark.parametrize("seed", [0, 1])
def test_reflex_tests_with_the_physiological_muscle_run_and_settle(seed):
    # The controller's per-sample reading of Q (issue 9) with the thesis rule: every stretched
    # muscle's commands shrink from the first window on and never reach the limit. Measured
    # (seed 0): 1.63, 1.04, 0.72, 0.70, ... for the right Quadriceps.
    result = experiment_1(seed=seed, muscle="physiological")
    for muscle, test in result.reflexes.items():
        commands = test.commands()
        assert test.fires_during_stretch, muscle
        assert 0.5 < commands[0] < 5.0
        assert loop_growth(commands) < 1.0, (muscle, commands[:8])
        largest = max(float(np.abs(w.command).max()) for w in test.windows)
        assert largest < result.config.reflex.limit
        assert np.all(np.isfinite(test.recording.sensor))
