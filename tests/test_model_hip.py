"""The hip as a body model: bit for bit the hip model of before (tests/hip_oracle.py)."""

import pickle

import numpy as np
import pytest
from hip_oracle import OracleHipModel

from reflexlite.bodies import hip_body
from reflexlite.bodies.hip import HIP, BodyParams, LegParams
from reflexlite.model import BodyModel
from reflexlite.muscles import EccerobotParams, HillParams
from reflexlite.protocol import ProtocolParams, learning_schedule
from reflexlite.simulation.simulate import simulate

BODIES = {
    "default": BodyParams(),
    "asymmetric": BodyParams(
        right=LegParams(mass=1.5, com_distance=0.15, inertia=0.08, damping=0.1,
                        quadriceps_origin=(0.1, 0.05), biceps_insertion=(-0.05, 0.3)),
        left=LegParams(length=0.5, ext1_anchor=(0.3, -0.5)),
        gravity=9.7,
    ),
}
MUSCLES = {"hill": HillParams(), "hill-hyperbolic": HillParams(force_velocity="hyperbolic", damping=50.0),
           "eccerobot": EccerobotParams()}
CASES = [(b, m) for b in BODIES for m in MUSCLES]


def models(body_name, muscle_name):
    params, muscle = BODIES[body_name], MUSCLES[muscle_name]
    return BodyModel(params, muscle), OracleHipModel(params, muscle)


@pytest.mark.parametrize(("body_name", "muscle_name"), CASES)
def test_state_layout_rest_state_and_equilibria_are_the_oracles(body_name, muscle_name):
    new, old = models(body_name, muscle_name)
    assert new.state_names == old.state_names and new.n_states == old.n_states
    np.testing.assert_array_equal(new.rest_state(), old.rest_state())  # bit for bit
    a = np.array([0.5, 0.0, 0.0, 1.0, 0.2, 0.0, 0.0, 0.3])
    np.testing.assert_array_equal(new.equilibrium(a), old.equilibrium(a))
    for side in ("R", "L"):
        assert new.static_torque(side, 0.3, a) == old.static_torque(side, 0.3, a)
    described = new.describe()
    assert {k: described[k] for k in old.describe()} == old.describe()  # and the planar body besides
    assert new.names == HIP


@pytest.mark.parametrize(("body_name", "muscle_name"), CASES)
def test_right_hand_side_and_sensors_are_the_oracles_bit_for_bit(body_name, muscle_name):
    new, old = models(body_name, muscle_name)
    rng = np.random.default_rng(5)
    for trial in range(30):
        a = np.where(rng.random(8) < 0.3, rng.uniform(0, 3, 8), 0.0) * (trial > 0)
        f, g = new.rhs(a), old.rhs(a)
        for _ in range(10):
            y = old.rest_state() + rng.normal(0, 1, old.n_states) * np.where(np.arange(old.n_states) < 4, 0.8, 1e-3)
            np.testing.assert_array_equal(f(0.0, y), g(0.0, y))
            for k, index in enumerate(new.limb_states):  # each limb alone, on its own state
                np.testing.assert_array_equal(new.limb_rhs(k, a)(0.0, y[index]), np.array(g(0.0, y))[index])
    states = old.rest_state()[:, None] + rng.normal(0, 0.5, (old.n_states, 200)) * np.where(
        np.arange(old.n_states) < 4, 1.0, 1e-3)[:, None]
    activation = rng.uniform(0, 2, (8, 200))
    want, got = old.channels(states, activation), new.channels(states, activation)
    assert set(got) == set(want)
    for name in want:
        np.testing.assert_array_equal(got[name], want[name], err_msg=name)
    np.testing.assert_allclose(new.mechanical_energy(states), old.mechanical_energy(states), rtol=1e-13)


@pytest.mark.parametrize("muscle_name", ["hill", "eccerobot"])
def test_joint_recordings_are_the_oracles_bit_for_bit(muscle_name, monkeypatch):
    # the joint path integrates the body's state as one ODE, as the hip always did: the same
    # right-hand side values at the same states give the same steps and the same samples
    new, old = models("default", muscle_name)
    plan = learning_schedule(ProtocolParams(n_smt=4, smt_wait=8.0), seed=2)
    rec = simulate(new, plan.schedule, limbs="joint", extra=("kinematics", "actuator"))
    monkeypatch.setattr(BodyModel, "rhs", lambda self, a: old.rhs(a))
    monkeypatch.setattr(BodyModel, "channels", lambda self, y, a: old.channels(y, a))
    ref = simulate(new, plan.schedule, limbs="joint", extra=("kinematics", "actuator"))
    np.testing.assert_array_equal(rec.sensor, ref.sensor)
    np.testing.assert_array_equal(rec.motor, ref.motor)


def test_hip_model_keeps_its_constructor_pickling_and_immutability():
    model = BodyModel(BODIES["asymmetric"], EccerobotParams())
    assert isinstance(model, BodyModel) and model.body_params == BODIES["asymmetric"]
    assert model.body == hip_body(BODIES["asymmetric"])
    again = pickle.loads(pickle.dumps(model))
    assert type(again) is BodyModel and again.describe() == model.describe()
    np.testing.assert_array_equal(again.rest_state(), model.rest_state())
    with pytest.raises(AttributeError, match="BodyModel is immutable"):
        model.muscle = HillParams()
    assert BodyModel(hip_body()).body_params is None and BodyModel("hip").body == BodyModel().body
    with pytest.raises(ValueError, match="body must be one of hip, leg, got 'knee'"):
        BodyModel("knee")
    with pytest.raises(ValueError, match="body must be a body name .* got int"):
        BodyModel(3)
