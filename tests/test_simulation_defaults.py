"""The simulator's default (fast) paths give the tight references' answers; speed lives in benchmarks/."""

import math

import numpy as np
import pytest
from hip_oracle import moment_arm, path_length

from reflexlite.bodies.hip import HIP, SIDES
from reflexlite.learning import ConnectivityLearner
from reflexlite.model import BodyModel
from reflexlite.muscles import EccerobotParams, HillParams
from reflexlite.muscles.eccerobot import cord_force, spool_acceleration
from reflexlite.muscles.hill import hill_force
from reflexlite.protocol import ProtocolParams, learning_schedule
from reflexlite.simulation.integrators import METHODS
from reflexlite.simulation.schedule import Schedule
from reflexlite.simulation.simulate import simulate


def reference_rhs(model, activation):
    """The oracle: the hip's equations from the public laws, one muscle at a time (slow).

    Written from the documented model only (``BodyModel``'s notes on rest
    lengths, the state layout, eq. 1 and eqs 2-5 as public functions), not
    from the model's own assembly.
    """
    a = [float(x) for x in activation]
    muscles, offset = [], 4
    for i, side in enumerate(SIDES):
        leg = model.body_params.leg(side)
        for m in leg.muscle_names():
            name = side + m
            origin, insertion = leg.attachments(m)
            hanging = float(path_length(origin, insertion, 0.0))
            params = model.muscle if name in HIP.leg else model.external
            if isinstance(params, HillParams):
                rest = params.rest_fraction * hanging
                muscles.append((i, origin, insertion, params, rest, None, a[HIP.actuators.index(name)]))
            else:
                free = hanging - params.pretension / params.K
                muscles.append((i, origin, insertion, params, free, offset, a[HIP.actuators.index(name)]))
                offset += 2
    assert offset == model.n_states

    def f(t, y):
        y = [float(x) for x in y]
        dy = [0.0] * len(y)
        for i, side in enumerate(SIDES):
            leg = model.body_params.leg(side)
            q, w = y[2 * i], y[2 * i + 1]
            torque = -model.body.gravity * leg.gravity_stiffness_per_g * math.sin(q) - leg.damping * w
            for j, origin, insertion, params, rest, o, act in muscles:
                if j != i:
                    continue
                length = float(path_length(origin, insertion, q))
                arm = float(moment_arm(origin, insertion, q))  # -dL/dq
                speed = -arm * w
                if o is None:
                    force = float(hill_force(act, length, speed, rest, params))
                else:
                    stretch = length - rest + params.r * y[o]
                    force = float(cord_force(stretch, speed + params.r * y[o + 1], params))
                    dy[o] = y[o + 1]
                    dy[o + 1] = float(spool_acceleration(act, y[o + 1], force, params))
                torque += force * arm
            dy[2 * i] = w
            dy[2 * i + 1] = torque / leg.hip_inertia
        return dy

    return f

MODELS = {
    "hill": lambda: BodyModel(),
    "hyperbolic": lambda: BodyModel(muscle=HillParams(force_velocity="hyperbolic", damping=50.0)),
    "eccerobot": lambda: BodyModel(muscle=EccerobotParams()),
    "ecc-backdrivable": lambda: BodyModel(muscle=EccerobotParams(driven_efficiency=0.09618)),
}


@pytest.mark.parametrize("name", sorted(MODELS))
def test_rhs_equals_the_oracle(name):
    # relaxed or active, any sign; the oracle's moment arm is computed apart from the length,
    # so the two agree to rounding, not bit for bit
    model = MODELS[name]()
    rng = np.random.default_rng(5)
    for _ in range(300):
        a = rng.uniform(-1.0, 3.0, 8) * (rng.random(8) < 0.5)
        y = rng.normal(0.0, 0.6, model.n_states)
        y[4:] *= 0.02  # spool states: small angles, speeds of either sign
        fast, ref = np.array(model.rhs(a)(0.0, y)), np.array(reference_rhs(model, a)(0.0, y))
        np.testing.assert_allclose(fast, ref, rtol=1e-9, atol=1e-9 * np.max(np.abs(ref)))


@pytest.mark.parametrize("method", ["odeint", "DOP853"])
def test_simulate_with_the_oracle_rhs_gives_the_same_recording(method, monkeypatch):
    # the simulator's bookkeeping (segments, sampling, sensors) does not depend on how rhs is written;
    # round-off differences between the two right-hand sides change the adaptive steps, so the
    # recordings agree to the integration tolerance (about 1e-8 here), not bit for bit
    model = BodyModel()
    schedule = Schedule.from_segments([(1.0, {}), (0.5, {"RQ": 2.0}), (3.0, {"LB": 0.1}), (2.0, {})])
    fast = simulate(model, schedule, method=method)
    monkeypatch.setattr(BodyModel, "rhs", reference_rhs)
    slow = simulate(model, schedule, method=method)
    np.testing.assert_allclose(fast.sensor, slow.sensor, rtol=0, atol=1e-6)


def test_methods_table_and_recorded_method():
    assert set(METHODS) == {"odeint", "RK23", "RK45", "DOP853", "Radau", "BDF", "LSODA"}
    model = BodyModel()
    schedule = Schedule.from_segments([(0.5, {}), (0.5, {"RQ": 2.0}), (1.0, {})])
    solver = simulate(model, schedule).metadata["solver"]
    assert solver == {"method": "odeint", "rtol": 1e-7, "atol": 1e-8, "limbs": "separate", "nfev": solver["nfev"]}
    old = simulate(model, schedule, method="DOP853").metadata["solver"]
    assert old["method"] == "DOP853" and old["limbs"] == "joint"  # the joint path, the hip's as it was
    with pytest.raises(ValueError, match="method"):
        simulate(model, schedule, method="odeint2")


# The default path (odeint) against a tight-tolerance reference and against the old default
# (solve_ivp: DOP853 for Hill, LSODA for ECCEROBOT, rtol 1e-6), on a learning stage of 8
# twitches. Stated tolerances of the default path: forces within 1e-5 N, lengths within
# 1e-7 m of the reference; identical motor columns; the same learned signs. Measured on
# this run: Hill 2.1e-6 N and 1.3e-8 m (the old default: 7.2e-6 N, 1.8e-8 m); ECCEROBOT,
# with its spool speeds' atol of 1e-6 rad/s, 7.0e-6 N and 5.5e-11 m (the old default:
# 2.0e-6 N, 7.3e-11 m).
TIGHT = {"hill": {"method": "DOP853", "rtol": 1e-10, "atol": 1e-12},
         "eccerobot": {"method": "Radau", "rtol": 1e-10, "atol": 1e-12}}
OLD_DEFAULT = {"hill": {"method": "DOP853", "rtol": 1e-6, "atol": 1e-9},
               "eccerobot": {"method": "LSODA", "rtol": 1e-6, "atol": 1e-9}}


def _signs(rec, plan):
    return np.sign(ConnectivityLearner(threshold=0.05, max_lag=5).fit(rec, rest_until=plan.rest_until).Q_)


@pytest.mark.slow
@pytest.mark.parametrize("muscle", ["hill", "eccerobot"])
def test_default_path_agrees_with_a_tight_reference_on_a_learning_stage(muscle):
    model = BodyModel(muscle=EccerobotParams()) if muscle == "eccerobot" else BodyModel()
    plan = learning_schedule(ProtocolParams(n_smt=8, smt_wait=12.0), seed=3)
    default = simulate(model, plan.schedule)
    assert default.metadata["solver"]["method"] == "odeint"
    tight = simulate(model, plan.schedule, **TIGHT[muscle])
    old = simulate(model, plan.schedule, **OLD_DEFAULT[muscle])
    np.testing.assert_array_equal(default.time, tight.time)
    np.testing.assert_array_equal(default.motor, tight.motor)
    assert np.max(np.abs(default.sensor[:, :4] - tight.sensor[:, :4])) < 1e-5
    assert np.max(np.abs(default.sensor[:, 4:] - tight.sensor[:, 4:])) < 1e-7
    # and it is a distinct computation, not the reference itself
    assert np.max(np.abs(default.sensor - tight.sensor)) > 0
    np.testing.assert_array_equal(_signs(default, plan), _signs(tight, plan))
    np.testing.assert_array_equal(_signs(default, plan), _signs(old, plan))


def test_default_path_agrees_with_solve_ivp_in_closed_loop():
    model = BodyModel()
    schedule = Schedule.from_segments([(0.5, {}), (2.0, {"RE2": 2.0}), (1.0, {})])

    def controller(t, sensors):
        return [0.0, 0.0, 0.0, 0.0] if sensors[4] < 0.351 else [0.5, 0.0, 0.0, 0.0]

    ref = simulate(model, schedule, controller=controller, extra=("kinematics",), **TIGHT["hill"])
    fast = simulate(model, schedule, controller=controller, extra=("kinematics",))
    np.testing.assert_array_equal(fast.motor, ref.motor)
    assert np.max(np.abs(fast.sensor[:, 4:8] - ref.sensor[:, 4:8])) < 1e-7


def test_experiment_check_is_the_same_on_every_path():
    from reflexlite.experiments import experiment_1

    protocol = ProtocolParams(n_smt=8)
    ref = experiment_1(seed=0, test_reflexes=False, protocol=protocol, method="DOP853")
    fast = experiment_1(seed=0, test_reflexes=False, protocol=protocol)
    np.testing.assert_array_equal(np.sign(ref.learner.Q_), np.sign(fast.learner.Q_))
    assert ref.correct == fast.correct


def test_model_is_immutable():
    model = BodyModel()
    with pytest.raises(AttributeError, match="immutable"):
        model.body = model.body
    with pytest.raises(AttributeError, match="immutable"):
        model.rhs = None
    with pytest.raises(AttributeError, match="immutable"):
        del model.muscle


def test_model_pickles_after_simulating():
    # sweeps send models to worker processes
    import pickle

    model = BodyModel()
    schedule = Schedule.from_segments([(0.5, {"RQ": 1.0})])
    first = simulate(model, schedule)
    clone = pickle.loads(pickle.dumps(model))
    np.testing.assert_array_equal(simulate(clone, schedule).sensor, first.sensor)
