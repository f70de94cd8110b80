"""The learning rules (thesis, differential, hebbian) behind ConnectivityLearner(rule=...).

Bodies: Experiment 1 (Hill) and 3 (ECCEROBOT) simulated here, and the MuJoCo
muscle-hip fixtures of ``tests/data`` (written by
``benchmarks/mujoco_muscle_hip.py``; no MuJoCo needed). On the MuJoCo hip
the expected pattern is the Hill one plus an inhibitory connection from each
antagonist's force: MuJoCo's muscles have a passive force-length curve, so
a twitch stretches the antagonist and raises its force (the same signs as
the thesis's ECCEROBOT table).
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from reflexlite import BodyModel, simulate
from reflexlite.expected.scores import learning_curve, selectivity
from reflexlite.expected.thesis import thesis_table
from reflexlite.learning import (
    RULES,
    ConnectivityLearner,
    DifferentialRule,
    HebbianRule,
    ThesisRule,
    differential_hebbian,
    hebbian_weights,
)
from reflexlite.muscles import EccerobotParams
from reflexlite.protocol import learning_schedule
from reflexlite.recording import load_recording

DATA = Path(__file__).parent / "data"
FIXTURES = ("mujoco_hip_after_seed0.csv", "mujoco_hip_after_seed1.csv", "mujoco_hip_before_seed0.csv")
AFTER = FIXTURES[:2]


@pytest.fixture(scope="module")
def exp1():
    return simulate(BodyModel(), learning_schedule(seed=0).schedule)


@pytest.fixture(scope="module")
def exp3():
    return simulate(BodyModel(muscle=EccerobotParams()), learning_schedule(seed=0).schedule)


@pytest.fixture(scope="module", params=FIXTURES)
def mujoco(request):
    return request.param, load_recording(DATA / request.param)


def signs(learner, table):
    expected = thesis_table(table).on(learner.motor_names_, learner.sensor_names_).signs
    return np.sign(learner.Q_).astype(int), expected


# --------------------------------------------------------------------------
# The parameter API
# --------------------------------------------------------------------------


def test_rules_table():
    assert sorted(RULES) == ["differential", "hebbian", "thesis"]
    assert RULES["thesis"] is ThesisRule and RULES["differential"] is DifferentialRule
    assert RULES["hebbian"] is HebbianRule


def test_get_params_deep_lists_the_rule_objects_parameters():
    learner = ConnectivityLearner(rule=HebbianRule(seed=3), threshold=0.1)
    shallow = learner.get_params(deep=False)
    assert set(shallow) == {"rule", "threshold", "max_lag", "margin"}
    deep = learner.get_params(deep=True)
    assert deep["rule__seed"] == 3 and deep["rule__tau"] == 1.0 and deep["threshold"] == 0.1
    assert set(deep) - set(shallow) == {"rule__tau", "rule__init_scale", "rule__seed", "rule__record_every"}
    # a rule given by name has no nested parameters
    assert ConnectivityLearner(rule="hebbian").get_params(deep=True) == ConnectivityLearner(
        rule="hebbian").get_params(deep=False)


def test_set_params_sets_and_returns_self():
    learner = ConnectivityLearner(rule=HebbianRule())
    assert learner.set_params(threshold=0.3, rule__seed=7, rule__tau=2.0) is learner
    assert learner.threshold == 0.3 and learner.rule.seed == 7 and learner.rule.tau == 2.0


@pytest.mark.parametrize(("params", "message"), [
    ({"nope": 1}, "ConnectivityLearner has no parameter 'nope'"),
    ({"rule__seed": 1}, "rule__seed: rule is 'thesis', not an object with parameters"),
])
def test_set_params_rejects_unknown_names(params, message):
    with pytest.raises(ValueError, match=message):
        ConnectivityLearner().set_params(**params)
    with pytest.raises(ValueError, match="HebbianRule has no parameter 'speed'"):
        HebbianRule().set_params(speed=1)


@pytest.mark.parametrize("bad", ["Thesis", "hebb", 3, None, HebbianRule])
def test_unknown_rule_is_a_value_error(bad, exp1):
    with pytest.raises(ValueError, match=r"rule must be one of \['differential', 'hebbian', 'thesis'\]"):
        ConnectivityLearner(rule=bad).fit(exp1)


@pytest.mark.parametrize(("rule", "bad"), [("thesis", 1.0), ("thesis", -0.1), ("differential", -1.0),
                                          ("hebbian", -0.5), ("differential", float("nan"))])
def test_threshold_ranges_per_rule(exp1, rule, bad):
    with pytest.raises(ValueError, match="threshold"):
        ConnectivityLearner(rule=rule, threshold=bad).fit(exp1)


@pytest.mark.parametrize(("field", "bad"), [("tau", 0.0), ("init_scale", -1.0), ("seed", -1), ("seed", 1.5),
                                            ("record_every", 0.0)])
def test_hebbian_parameters_are_checked_in_fit(exp1, field, bad):
    rule = HebbianRule(**{field: bad})  # stored as given
    assert getattr(rule, field) == bad
    with pytest.raises(ValueError, match=field):
        ConnectivityLearner(rule=rule).fit(exp1)


def test_to_dict_records_rule_and_parameters(exp1):
    data = ConnectivityLearner(rule=HebbianRule(seed=np.int64(4))).fit(exp1).to_dict()
    assert data["rule"] == "hebbian" and data["threshold"] == 0.04 and data["max_lag"] is None
    assert data["rule_params"] == {"tau": 1.0, "init_scale": 0.01, "seed": 4, "record_every": 1.0}
    json.dumps(data)  # plain Python values only
    data = ConnectivityLearner(rule="differential").fit(exp1).to_dict()
    assert (data["rule"], data["threshold"], data["max_lag"], data["rule_params"]) == ("differential", 0.2, 10, {})


def test_refit_with_another_rule_drops_the_old_rules_attributes(exp1):
    learner = ConnectivityLearner(rule="hebbian").fit(exp1)
    assert hasattr(learner, "history_Q_")
    learner.set_params(rule="thesis").fit(exp1)
    assert not hasattr(learner, "history_Q_") and learner.rule_.name == "thesis"


# --------------------------------------------------------------------------
# The thesis rule is unchanged
# --------------------------------------------------------------------------


def test_thesis_rule_matches_its_stored_results_from_commit_562079f():
    # The reference was computed on another machine. What is discrete there (the adjacency, the best
    # lags, the signs of Q) must be identical; C is a ratio of sample counts (an elementwise IEEE
    # comparison decides each count, the same on every CPU) and Q a sum over at most a few thousand
    # samples, whose order SIMD and BLAS may change: n * eps ~ 1e4 * 1.1e-16 ~ 1e-12 of the largest
    # term. rtol 1e-10 with atol 1e-10 of the matrix's largest entry admits that and nothing more:
    # any change to eqs. 6-9 themselves moves Q by far more (the smallest stored |Q| is 4e-3).
    reference = json.loads((DATA / "thesis_rule_562079f.json").read_text())["results"]
    assert sorted(reference) == sorted(FIXTURES)
    for name, want in reference.items():
        learner = ConnectivityLearner(rule="thesis").fit(load_recording(DATA / name))
        want = {key: np.array(value) for key, value in want.items()}
        np.testing.assert_array_equal(learner.A_, want["A"], err_msg=f"{name} A")
        np.testing.assert_array_equal(learner.best_lag_, want["best_lag"], err_msg=f"{name} best_lag")
        np.testing.assert_array_equal(np.sign(learner.Q_), np.sign(want["Q"]), err_msg=f"{name} sign(Q)")
        for key, got in (("C", learner.C_), ("Q", learner.Q_)):
            scale = np.abs(want[key]).max()
            np.testing.assert_allclose(got, want[key], rtol=1e-10, atol=1e-10 * scale, err_msg=f"{name} {key}")


# --------------------------------------------------------------------------
# Every rule on every body
# --------------------------------------------------------------------------


@pytest.mark.parametrize("rule", sorted(RULES))
def test_every_rule_learns_experiment_1_and_3(rule, exp1, exp3):
    for rec, table in ((exp1, "hill"), (exp3, "eccerobot")):
        learner = ConnectivityLearner(rule=rule).fit(rec)
        got, want = signs(learner, table)
        np.testing.assert_array_equal(got, want, err_msg=f"{rule} on {table}")
        assert selectivity(learner.C_, want) == 1.0 and selectivity(learner.Q_, want, signed=True) == 1.0


@pytest.mark.parametrize("rule", ["differential", "hebbian"])
def test_differential_and_hebbian_learn_the_mujoco_hip(rule, mujoco):
    name, rec = mujoco
    learner = ConnectivityLearner(rule=rule).fit(rec)
    got, want = signs(learner, "eccerobot")
    np.testing.assert_array_equal(got, want, err_msg=name)
    assert selectivity(learner.Q_, want, signed=True) == 1.0


def test_thesis_rule_limitation_mujoco_force_sign(mujoco):
    """Documented limitation of eqs. 6-9: the MuJoCo hip's homonymous force connections.

    Counterexample (``mujoco_hip_after_seed0.csv``): with the sensors read
    after each 50 ms step a twitch's force leaves its noise band at the
    onset (1 sample) and while the force-velocity curve pulls it down (3),
    then for 5 samples of deactivation after the end. Eq. 7's best lag is 5,
    which puts eq. 9's window on the fall after the twitch: ``Q(M_RQ ->
    F_RQ) = +0.036`` (excitatory) where the thesis expects inhibition. Every
    length connection comes out right.
    """
    name, rec = mujoco
    learner = ConnectivityLearner(rule="thesis").fit(rec)
    got, want = signs(learner, "eccerobot")
    forces = np.arange(4)
    homonymous = got[forces, forces]
    lengths = np.s_[:, 4:]
    np.testing.assert_array_equal(got[lengths], want[lengths])
    if name in AFTER:
        np.testing.assert_array_equal(homonymous, [1, 1, 1, 1])  # all four wrong
        assert np.all(learner.best_lag_[forces, forces] >= 4)
        if name == "mujoco_hip_after_seed0.csv":
            assert learner.Q_[0, 0] == pytest.approx(0.036, abs=5e-4) and learner.best_lag_[0, 0] == 5
    else:  # sensors read before the command: one of four flips (M_LQ -> F_LQ, lag 5)
        np.testing.assert_array_equal(homonymous, [-1, -1, 1, -1])
        assert learner.best_lag_[2, 2] == 5


# --------------------------------------------------------------------------
# The differential rule
# --------------------------------------------------------------------------


def test_differential_by_hand():
    # One twitch of amplitude 2 on samples 1-2; the sensor steps +1 one sample after each edge.
    dm = np.array([[0.0], [2.0], [0.0], [-2.0], [0.0], [0.0]])
    ds = np.array([[0.0], [0.0], [1.0], [0.0], [-1.0], [0.0]])
    Q, lag = differential_hebbian(dm, ds, max_lag=1)
    # -(2 * 1 + (-2) * (-1)) / ((2 + 2) * 1) = -1, every term at lag 1
    np.testing.assert_allclose(Q, [[-1.0]])
    np.testing.assert_array_equal(lag, [[1]])
    Q0, _ = differential_hebbian(dm, ds, max_lag=0)
    np.testing.assert_allclose(Q0, [[0.0]])  # nothing at lag 0


def test_differential_onset_and_end_add_with_the_same_sign():
    # A force-like sensor: steps up at the onset, down at the end -> both edges inhibitory.
    dm = np.zeros((40, 1))
    dm[10], dm[20] = 2.0, -2.0
    sensor = np.zeros(40)
    sensor[11:21] = 5.0  # up one sample after the onset, down one after the end
    ds = np.diff(sensor, prepend=0.0)[:, None]
    both, _ = differential_hebbian(dm, ds, 3)
    onset_only, _ = differential_hebbian(np.where(dm > 0, dm, 0.0), ds, 3)
    end_only, _ = differential_hebbian(np.where(dm < 0, dm, 0.0), ds, 3)
    assert both[0, 0] < 0 and onset_only[0, 0] < 0 and end_only[0, 0] < 0


def test_differential_errors():
    with pytest.raises(ValueError, match="motor_step has 3 samples but sensor_step has 2"):
        differential_hebbian(np.zeros((3, 1)), np.zeros((2, 1)), 1)
    with pytest.raises(ValueError, match=r"max_lag \(3\) must be smaller"):
        differential_hebbian(np.zeros((3, 1)), np.zeros((3, 1)), 3)
    with pytest.raises(ValueError, match="max_lag must be a non-negative integer"):
        differential_hebbian(np.zeros((3, 1)), np.zeros((3, 1)), 1.0)


# --------------------------------------------------------------------------
# The Hebbian rule
# --------------------------------------------------------------------------


def test_hebbian_fixed_point_is_the_mean_rate_through_the_range():
    dt = np.full(4000, 0.05)
    motor = np.ones((4000, 1))
    # A steady rise of 0.2 per second through a range of 40: W -> 0.2 / 40 = 0.005 per second.
    ramp = np.arange(4000.0)[:, None] * 0.01
    W, changed, recorded, scale = hebbian_weights(motor, ramp, np.full_like(ramp, 0.2), dt, tau=1.0,
                                                  initial=np.zeros((1, 1)), sensor_start=([0.0], [40.0]),
                                                  record_at=[0, 19, 3999])
    assert W[0, 0] == pytest.approx(0.005, rel=0.02)
    assert changed.size == 4000 and np.all(scale == 1.0)
    # recorded after samples 0, 19 and 3999: one step, 20 steps of 5 % towards 0.005, the end
    np.testing.assert_allclose(recorded[:, 0, 0], [0.05 * 0.005, (1 - 0.95**20) * 0.005, W[0, 0]], rtol=1e-12)
    # An oscillation (up two samples, down two) averages out: W -> 0 from any start.
    sensor = np.tile([0.0, 0.2, 0.4, 0.2], 1000)[:, None]
    derivative = np.diff(sensor, axis=0, prepend=0.0) / 0.05
    W, *_ = hebbian_weights(motor, sensor, derivative, dt, tau=1.0, initial=np.ones((1, 1)))
    assert abs(W[0, 0]) < 0.2


def test_hebbian_weights_do_not_change_while_the_motor_rests():
    motor = np.zeros((50, 2))
    motor[10:20, 0] = 2.0
    derivative = np.random.default_rng(0).standard_normal((50, 3))
    initial = np.full((2, 3), 0.1)
    sensor = np.cumsum(derivative, axis=0) * 0.05
    W, changed, recorded, _ = hebbian_weights(motor, sensor, derivative, np.full(50, 0.05), tau=1.0,
                                              initial=initial, record_at=[5, 9, 30, 49])
    np.testing.assert_array_equal(changed, np.arange(10, 20))
    np.testing.assert_array_equal(recorded[0], initial)  # before the twitch
    np.testing.assert_array_equal(recorded[1], initial)
    np.testing.assert_array_equal(recorded[2], W)  # after it, unchanged while resting
    np.testing.assert_array_equal(recorded[3], W)
    np.testing.assert_array_equal(W[1], initial[1])  # motor 1 never active: row untouched
    assert not np.allclose(W[0], initial[0])


def test_hebbian_is_deterministic_and_seeded(exp1):
    a = ConnectivityLearner(rule=HebbianRule(seed=1)).fit(exp1)
    b = ConnectivityLearner(rule=HebbianRule(seed=1)).fit(exp1)
    c = ConnectivityLearner(rule=HebbianRule(seed=2)).fit(exp1)
    np.testing.assert_array_equal(a.history_Q_, b.history_Q_)
    assert not np.array_equal(a.history_Q_[0], c.history_Q_[0])  # other random start
    np.testing.assert_array_equal(np.sign(a.Q_), np.sign(c.Q_))  # same signs learned


def test_hebbian_learning_curve_on_experiment_1(exp1):
    learner = ConnectivityLearner(rule="hebbian").fit(exp1)
    expected = thesis_table("hill").on(learner.motor_names_, learner.sensor_names_).signs
    curve = learning_curve(learner, expected)
    assert curve.time[0] == pytest.approx(20.0) and curve.time[-1] == pytest.approx(exp1.time[-1])
    assert np.all(np.diff(curve.time) > 0) and curve.time.size == curve.selectivity.size
    # starts from random weights (chance level), ends perfectly selective
    assert 0.2 < curve.selectivity[0] < 0.8 and curve.sign_agreement[0] < 0.9
    assert curve.selectivity[-1] == 1.0 and curve.sign_agreement[-1] == 1.0
    np.testing.assert_allclose(curve.selectivity[-1], selectivity(learner.C_, expected))
    # weights stay within the range of the presynaptic activity (here well below 2 ranges per second)
    assert np.abs(learner.weights_).max() < 2.0


def test_learning_curve_needs_a_rule_that_records_one(exp1):
    learner = ConnectivityLearner().fit(exp1)
    with pytest.raises(ValueError, match="no recorded weights \\(rule 'thesis'\\)"):
        learning_curve(learner, thesis_table("hill").on(learner.motor_names_, learner.sensor_names_).signs)
