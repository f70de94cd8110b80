"""The MuJoCo muscle hip (skipped without ``mujoco``): the fixtures reproduce, and the issue's finding.

Not timed: these check that ``tests/data`` is what the generator writes and
that the thesis rule's failure on a MuJoCo muscle recording (issue 10) shows
on the full Experiment 1 protocol too.
"""

from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("mujoco")

import mujoco_muscle_hip as hip

from reflexlite.expected.thesis import thesis_table
from reflexlite.learning import ConnectivityLearner
from reflexlite.recording import load_recording

DATA = Path(__file__).parent.parent / "tests" / "data"


@pytest.mark.parametrize(("name", "convention", "seed"), [
    ("mujoco_hip_after_seed0.csv", "after", 0),
    ("mujoco_hip_before_seed0.csv", "before", 0),
    ("mujoco_hip_after_seed1.csv", "after", 1),
])
def test_fixtures_are_what_the_generator_writes(name, convention, seed):
    rec, plan = hip.fixture(convention, seed=seed)
    stored = load_recording(DATA / name)
    assert plan.rest_until == 20.0
    np.testing.assert_array_equal(stored.time, rec.time)
    np.testing.assert_array_equal(stored.motor, rec.motor)
    # a MuJoCo release may move a value by a quantisation step; the fixtures' own MuJoCo gives identical values
    np.testing.assert_allclose(stored.sensor, rec.sensor, rtol=0, atol=2e-4)


@pytest.mark.parametrize("convention", ["after", "before"])
def test_issue_finding_on_the_full_protocol(exp1_plan, convention):
    rec = hip.record(exp1_plan.schedule, convention=convention)
    want = thesis_table("eccerobot").on(rec.motor_names, rec.sensor_names).signs
    thesis = ConnectivityLearner(rule="thesis").fit(rec, rest_until=exp1_plan.rest_until)
    forces = np.arange(4)
    got = np.sign(thesis.Q_)
    np.testing.assert_array_equal(got[:, 4:], want[:, 4:])  # every length connection right
    if convention == "after":  # every homonymous force connection wrong
        np.testing.assert_array_equal(got[forces, forces], [1, 1, 1, 1])
    for rule in ("differential", "hebbian"):
        learner = ConnectivityLearner(rule=rule).fit(rec, rest_until=exp1_plan.rest_until)
        np.testing.assert_array_equal(np.sign(learner.Q_), want, err_msg=rule)


@pytest.mark.parametrize("convention", ["after", "before"])
@pytest.mark.parametrize(("tau_act", "tau_deact"), [(0.005, 0.005), (0.005, 0.02), (0.01, 0.04), (0.02, 0.06),
                                                    (0.03, 0.06), (0.06, 0.06)])
def test_activation_time_constants(tau_act, tau_deact, convention):
    """Invariance (b) on the MuJoCo hip: activation time constants of 5-60 ms.

    The differential and Hebbian rules learn every sign; the thesis rule
    gives 1-5 connections the wrong sign in 9 of these 12 cases: every
    "after" case, and "before" at (5, 5), (10, 40) and (60, 60) ms.
    """
    rec, _ = hip.fixture(convention, seed=0, hip=hip.MuscleHip(tau_act=tau_act, tau_deact=tau_deact))
    want = thesis_table("eccerobot").on(rec.motor_names, rec.sensor_names).signs
    for rule in ("differential", "hebbian"):
        np.testing.assert_array_equal(np.sign(ConnectivityLearner(rule=rule).fit(rec).Q_), want, err_msg=rule)
    if convention == "after":  # the thesis rule's limitation, at every one of these time constants
        assert np.any(np.sign(ConnectivityLearner(rule="thesis").fit(rec).Q_) != want)
