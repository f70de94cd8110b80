"""Experiments on the six-muscle leg: the table its mechanics predict, its reflexes, and ``--body``.

Experiment 1 on the leg, seed 0: the learned table is checked against the
table the leg's mechanics predict, and each of the twelve leg muscles is
stretched from outside (by its ``names.stretcher``) with the learned Q in the
loop, with and without the force sensors.
"""

import json

import numpy as np
import pytest

from reflexlite.cli import main
from reflexlite.experiments import ExperimentConfig, ReflexParams, experiment_1
from reflexlite.sweep.parameters import experiment_config


@pytest.fixture(scope="module")
def leg():
    return experiment_1(0, body="leg")


def _first_commands(test):
    window = test.windows[0]
    return dict(zip(window.motor_names, window.command))


def _q(result, motor, sensor):
    learner = result.learner
    return learner.Q_[learner.motor_names_.index(motor), learner.sensor_names_.index(sensor)]


@pytest.mark.slow
def test_the_leg_learns_the_table_its_mechanics_predict(leg):
    assert leg.check.basis == "prediction" and leg.correct, leg.check.to_dict()
    assert leg.plan.schedule.actuators == leg.config.names().actuators
    assert leg.config.protocol.n_smt == 90  # 7.5 twitches per leg muscle, as in the thesis
    saved = json.loads(json.dumps(leg.to_dict()))  # connectivity.json's content
    assert saved["body"] == "leg" and saved["check"]["basis"] == "prediction"
    assert saved["predicted"]["signs"] == leg.config.expected().signs.tolist() == leg.expected.signs.tolist()
    assert saved["predicted"]["comparison"]["correct"]


@pytest.mark.slow
def test_every_leg_muscle_is_stretched_and_fires_its_myotatic_reflex(leg):
    names = leg.config.names()
    assert set(leg.reflexes) == set(names.leg)
    for muscle, test in leg.reflexes.items():
        stretch = test.recording.channel(names.length(muscle))
        start = test.recording.time < test.stimulus[0]
        assert stretch.max() > stretch[start].max() + 1e-3, muscle  # the stretcher lengthens it
        assert _q(leg, names.motor(muscle), names.length(muscle)) > 0
        assert test.fires_during_stretch, muscle
        assert _first_commands(test)[names.motor(muscle)] > 0, muscle


@pytest.mark.slow
def test_stretching_a_leg_muscle_inhibits_its_antagonist_as_the_table_says(leg):
    names = leg.config.names()
    for muscle, test in leg.reflexes.items():
        other = names.antagonist[muscle]
        assert _q(leg, names.motor(other), names.length(muscle)) < 0, muscle  # reciprocal inhibition learned
        assert _first_commands(test)[names.motor(other)] < 0, muscle  # and used


@pytest.mark.slow
def test_stretching_a_two_joint_muscle_drives_every_muscle_of_its_leg_as_its_column_says(leg):
    names = leg.config.names()
    for muscle in ("RRF", "RHAM", "LRF", "LHAM"):
        commands = _first_commands(leg.reflexes[muscle])
        for motor in (names.motor(m) for m in names.limb_muscles(names.limb[muscle])):
            q = _q(leg, motor, names.length(muscle))
            assert q != 0 and np.sign(commands[motor]) == np.sign(q), (muscle, motor)
        other_leg = [names.motor(m) for m in names.leg if names.limb[m] != names.limb[muscle]]
        assert max(abs(commands[m]) for m in other_leg) < 1e-6 * max(abs(c) for c in commands.values())


@pytest.mark.slow
def test_the_force_sensors_deepen_the_drop_of_every_leg_reflex(leg):
    # the reverse myotatic reflex: without the force sensors the second command falls less
    for muscle, test in leg.reflexes.items():
        assert test.force_contribution > 0.05, (muscle, test.force_contribution)


def test_the_body_is_a_config_field_and_a_sweep_axis():
    assert ExperimentConfig().body == "hip" and ExperimentConfig().names().leg == ("RQ", "RB", "LQ", "LB")
    config = experiment_config({"body": "leg"})
    assert config.body == "leg" and config.model().names.leg[:2] == ("RHF", "RHE")
    assert config.expected().basis == "prediction" and ExperimentConfig().expected().basis == "thesis"
    with pytest.raises(ValueError, match="body must be one of"):
        experiment_config({"body": "knee"})
    with pytest.raises(ValueError, match="reflex.muscles"):
        ExperimentConfig(body="leg", reflex=ReflexParams(muscles=("RQ",)))


def test_a_bad_body_name_exits_2_with_one_line(tmp_path, capsys):
    code = main(["experiment", "1", "--body", "knee", "--out", str(tmp_path / "out"), "--no-figures"])
    err = capsys.readouterr().err
    assert code == 2 and len(err.strip().splitlines()) == 1 and "knee" in err
    assert not (tmp_path / "out").exists()
