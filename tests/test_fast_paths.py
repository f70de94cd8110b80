"""Fast paths give the reference's answers (issue 5). No timing here: speed lives in benchmarks/."""

import numpy as np
import pytest

from reflexlite.learner import ConnectivityLearner
from reflexlite.model import HipModel
from reflexlite.muscles import EccerobotParams, HillParams
from reflexlite.protocol import ProtocolParams, learning_schedule
from reflexlite.schedule import Schedule
from reflexlite.simulate import FAST_METHODS, simulate

MODELS = {
    "hill": lambda: HipModel(),
    "hyperbolic": lambda: HipModel(muscle=HillParams(force_velocity="hyperbolic", damping=50.0)),
    "eccerobot": lambda: HipModel(muscle=EccerobotParams()),
    "ecc-backdrivable": lambda: HipModel(muscle=EccerobotParams(driven_efficiency=0.09618)),
}


@pytest.mark.parametrize("name", sorted(MODELS))
def test_generated_rhs_equals_the_law_loop_exactly(name):
    # same operations in the same order: bit-for-bit equal, relaxed or active, any sign
    model = MODELS[name]()
    rng = np.random.default_rng(5)
    for _ in range(300):
        a = rng.uniform(-1.0, 3.0, 8) * (rng.random(8) < 0.5)
        y = rng.normal(0.0, 0.6, model.n_states)
        y[4:] *= 0.02  # spool states: small angles, speeds of either sign
        fast, ref = model.rhs(a)(0.0, y), model.rhs_reference(a)(0.0, y)
        assert fast == ref, (a, y)


def test_default_path_is_unchanged_by_the_generated_rhs():
    # the default simulate() path with the reference loop as right-hand side: identical recording
    model = HipModel()
    schedule = Schedule.from_segments([(1.0, {}), (0.5, {"RQ": 2.0}), (3.0, {"LB": 0.1}), (2.0, {})])
    fast = simulate(model, schedule)
    slow_model = HipModel()
    slow_model.rhs = slow_model.rhs_reference
    slow = simulate(slow_model, schedule)
    np.testing.assert_array_equal(fast.sensor, slow.sensor)
    assert fast.metadata["solver"]["nfev"] == slow.metadata["solver"]["nfev"]


def test_odeint_is_opt_in_and_recorded():
    assert FAST_METHODS == ("odeint",)
    model = HipModel()
    schedule = Schedule.from_segments([(0.5, {}), (0.5, {"RQ": 2.0}), (1.0, {})])
    assert simulate(model, schedule).metadata["solver"]["method"] == "DOP853"
    assert simulate(model, schedule, method="odeint").metadata["solver"]["method"] == "odeint"
    with pytest.raises(ValueError, match="method"):
        simulate(model, schedule, method="odeint2")


@pytest.mark.parametrize("muscle", ["hill", "eccerobot"])
def test_odeint_agrees_with_the_reference_on_a_learning_stage(muscle):
    # stated tolerances (reflexlite.integrators.odeint): lengths 1e-6 m, forces 1e-3 N, same signs
    model = HipModel(muscle=EccerobotParams()) if muscle == "eccerobot" else HipModel()
    plan = learning_schedule(ProtocolParams(n_smt=8, smt_wait=12.0), seed=3)
    ref = simulate(model, plan.schedule)
    fast = simulate(model, plan.schedule, method="odeint")
    np.testing.assert_array_equal(fast.time, ref.time)
    np.testing.assert_array_equal(fast.motor, ref.motor)
    assert np.max(np.abs(fast.sensor[:, 4:] - ref.sensor[:, 4:])) < 1e-6
    assert np.max(np.abs(fast.sensor[:, :4] - ref.sensor[:, :4])) < 1e-3
    signs = []
    for rec in (ref, fast):
        learner = ConnectivityLearner(threshold=0.05, max_lag=5).fit(rec, rest_until=plan.rest_until)
        signs.append(np.sign(learner.Q_))
    np.testing.assert_array_equal(signs[0], signs[1])


def test_odeint_agrees_in_closed_loop():
    model = HipModel()
    schedule = Schedule.from_segments([(0.5, {}), (2.0, {"RE2": 2.0}), (1.0, {})])

    def controller(t, sensors):
        return [0.0, 0.0, 0.0, 0.0] if sensors[4] < 0.351 else [0.5, 0.0, 0.0, 0.0]

    ref = simulate(model, schedule, controller=controller, extra=("kinematics",))
    fast = simulate(model, schedule, controller=controller, extra=("kinematics",), method="odeint")
    np.testing.assert_array_equal(fast.motor, ref.motor)
    assert np.max(np.abs(fast.sensor[:, 4:8] - ref.sensor[:, 4:8])) < 1e-6


def test_experiment_check_is_the_same_with_odeint():
    from reflexlite.experiments import experiment_1

    protocol = ProtocolParams(n_smt=8)
    ref = experiment_1(seed=0, reflex=False, protocol=protocol)
    fast = experiment_1(seed=0, reflex=False, protocol=protocol, method="odeint")
    np.testing.assert_array_equal(np.sign(ref.learner.Q_), np.sign(fast.learner.Q_))
    assert ref.correct == fast.correct


def test_model_pickles_after_simulating():
    # sweeps send models to worker processes: the cache of generated functions must not block that
    import pickle

    model = HipModel()
    schedule = Schedule.from_segments([(0.5, {"RQ": 1.0})])
    first = simulate(model, schedule)
    clone = pickle.loads(pickle.dumps(model))
    np.testing.assert_array_equal(simulate(clone, schedule).sensor, first.sensor)
