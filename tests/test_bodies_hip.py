"""The thesis's hip: its geometry and parameters, its channel names, and its model bit for bit the frozen oracle's.
"""

import pickle
from dataclasses import replace

import numpy as np
import pytest
from hip_oracle import OracleHipModel, lengthening_speed, moment_arm, path_length
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from reflexlite.bodies import hip_body
from reflexlite.bodies.hip import HIP, BodyParams, LegParams
from reflexlite.model import BodyModel
from reflexlite.model.ode import limb_rhs
from reflexlite.muscles import EccerobotParams, HillParams
from reflexlite.protocol import ProtocolParams, learning_schedule
from reflexlite.simulation.simulate import simulate


def side_rhs(body, model, side, activation):
    """The limb's right-hand side with the model's laws, and where its state sits in the model's."""
    limb = body.limb(side)
    hanging = limb.hanging_lengths(body.gravity)
    kernels, index, offset = [], [f"q_{side}", f"dq_{side}"], 2
    a = dict(zip(HIP.actuators, activation))
    for m in limb.all_names:
        params = model.muscle if m in limb.muscle_names else model.external
        law = params.bind(hanging[m])
        kernels.append(law.kernel(a[side + m], offset))
        index += [f"{s}_{side}{m}" for s in law.state_names]
        offset += law.n_states
    positions = [model.state_names.index(name) for name in index]
    return limb_rhs(limb, body.gravity, kernels, offset), positions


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


LEG = LegParams()
LEG_MUSCLE_NAMES = LEG.muscle_names()
Q_GRID = np.linspace(-0.8, 0.8, 33)

coord = st.floats(-0.5, 0.5, allow_nan=False)


def _fd_derivative(origin, insertion, q, h=1e-6):
    return (path_length(origin, insertion, q + h) - path_length(origin, insertion, q - h)) / (2 * h)


@pytest.mark.slow
@pytest.mark.parametrize("body_name", list(BODIES))
@pytest.mark.parametrize("muscle_name", list(MUSCLES))
def test_limb_right_hand_sides_are_the_hip_models_bit_for_bit(body_name, muscle_name):
    params = BODIES[body_name]
    model = BodyModel(params, MUSCLES[muscle_name])
    body = hip_body(params)
    rng = np.random.default_rng(5)
    for trial in range(40):
        activation = np.where(rng.random(8) < 0.3, rng.uniform(0, 3, 8), 0.0)
        if trial == 0:
            activation[:] = 0.0
        f = model.rhs(activation)
        limbs = [side_rhs(body, model, side, activation) for side in ("R", "L")]
        for _ in range(10):
            y = model.rest_state() + rng.normal(0, 1, model.n_states) * np.where(
                np.arange(model.n_states) < 4, 0.8, 1e-3)
            want = np.array(f(0.0, y))
            got = np.empty_like(want)
            for g, positions in limbs:
                got[positions] = g(0.0, y[positions])
            np.testing.assert_array_equal(got, want)  # bit for bit


def test_hip_names_and_lengths_are_the_hip_models():
    body = hip_body()
    assert body.leg_actuators() == HIP.leg
    assert body.external_actuators() == HIP.external
    assert body.actuators() == HIP.actuators
    assert body.split("LE2") == ("L", "E2")
    leg = BodyParams().right
    hanging = body.limb("R").hanging_lengths(body.gravity)
    for m in leg.muscle_names():
        assert hanging[m] == pytest.approx(float(path_length(*leg.attachments(m), 0.0)), rel=1e-15)
    assert body.limb("R").stretched_by("E2") == ("Q",)
    assert body.limb("R").stretchers("B") == ("E1",)


def test_hip_inertia_and_gravity_are_carried_over():
    leg = replace(LegParams(), inertia=0.09)
    limb = hip_body(BodyParams(right=leg)).limb("R")
    assert limb.chain.mass_matrix([0.3])[0, 0] == pytest.approx(0.09, rel=1e-15)
    assert limb.chain.first_moments[0] == pytest.approx(leg.gravity_stiffness_per_g, rel=1e-15)


def test_bad_input_is_rejected():
    with pytest.raises(ValueError, match="body must be a BodyParams"):
        hip_body("hip")
    with pytest.raises(ValueError, match="side must be one of R, L"):
        hip_body().limb("X")
    with pytest.raises(ValueError, match="unknown muscle 'RX'"):
        hip_body().split("RX")


@pytest.mark.parametrize("muscle_name", list(MUSCLES))
def test_limb_sensors_are_the_hip_models_bit_for_bit(muscle_name):
    model = BodyModel(BODIES["asymmetric"], MUSCLES[muscle_name])
    body = hip_body(BODIES["asymmetric"])
    rng = np.random.default_rng(6)
    states = model.rest_state()[:, None] + rng.normal(0, 0.5, (model.n_states, 200)) * np.where(
        np.arange(model.n_states) < 4, 1.0, 1e-3)[:, None]
    activation = rng.uniform(0, 2, (8, 200))
    want = model.channels(states, activation)
    for i, side in enumerate(("R", "L")):
        limb = body.limb(side)
        q, dq = states[2 * i : 2 * i + 1], states[2 * i + 1 : 2 * i + 2]
        lengths, speeds = limb.lengths(q), limb.lengthening_speeds(q, dq)
        hanging = limb.hanging_lengths(body.gravity)
        for m in limb.muscle_names:
            law = model.muscle.bind(hanging[m])
            offset = model.state_names.index(f"{law.state_names[0]}_{side}{m}") if law.state_names else 0
            force = law.force(activation[HIP.actuators.index(side + m)], lengths[m], speeds[m], states, offset)
            np.testing.assert_array_equal(lengths[m], want[f"L_{side}{m}"])
            np.testing.assert_array_equal(force * np.ones(200), want[f"F_{side}{m}"])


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


@pytest.mark.slow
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


@pytest.mark.parametrize("muscle", LEG_MUSCLE_NAMES)
def test_moment_arm_is_minus_derivative_of_path_length(muscle):
    origin, insertion = LEG.attachments(muscle)
    fd = _fd_derivative(origin, insertion, Q_GRID)
    np.testing.assert_allclose(moment_arm(origin, insertion, Q_GRID), -fd, rtol=1e-7, atol=1e-9)


@settings(max_examples=60, deadline=None)
@given(ox=coord, oy=coord, u=coord, v=coord, q=st.floats(-1.5, 1.5))
def test_moment_arm_matches_finite_differences_for_any_geometry(ox, oy, u, v, q):
    origin, insertion = (ox, oy), (u, v)
    with np.errstate(all="ignore"):
        # the derivative of |x| is ill-conditioned near the kink
        assume(path_length(origin, insertion, q) > 1e-2)
    fd = _fd_derivative(origin, insertion, q)
    assert moment_arm(origin, insertion, q) == pytest.approx(-fd, rel=1e-6, abs=1e-8)


def test_lengthening_speed_is_chain_rule_and_matches_trajectory():
    origin, insertion = LEG.attachments("Q")
    t = np.linspace(0, 1, 2001)
    q, dq = 0.4 * np.sin(3 * t), 1.2 * np.cos(3 * t)
    speed = lengthening_speed(origin, insertion, q, dq)
    numeric = np.gradient(path_length(origin, insertion, q), t)
    np.testing.assert_allclose(speed[5:-5], numeric[5:-5], atol=2e-6)


def test_default_magnitudes_match_the_thesis():
    # leg muscles of 30-40 cm on opposite sides of the hip
    for m in ("Q", "B"):
        assert 0.30 <= path_length(*LEG.attachments(m), 0.0) <= 0.40
    arm_q, arm_b = (moment_arm(*LEG.attachments(m), 0.0) for m in ("Q", "B"))
    assert arm_q > 0 > arm_b
    # flexing the hip shortens the Quadriceps and lengthens the Biceps
    assert path_length(*LEG.attachments("Q"), 0.2) < path_length(*LEG.attachments("Q"), 0.0)
    assert path_length(*LEG.attachments("B"), 0.2) > path_length(*LEG.attachments("B"), 0.0)
    # Ext1 pulls forward (flexes), Ext2 pulls back
    assert moment_arm(*LEG.attachments("E1"), 0.0) > 0 > moment_arm(*LEG.attachments("E2"), 0.0)


def test_default_inertia_is_a_uniform_rod_and_follows_replaced_fields():
    from dataclasses import replace

    leg = replace(LegParams(), mass=2.0, length=0.5)
    assert leg.hip_inertia == pytest.approx(2.0 * 0.5**2 / 3)


@pytest.mark.parametrize(
    "kwargs, field",
    [
        ({"mass": -1.0}, "mass"),
        ({"mass": float("nan")}, "mass"),
        ({"mass": "1.2"}, "mass"),
        ({"mass": True}, "mass"),
        ({"length": 0.0}, "length"),
        ({"length": float("inf")}, "length"),
        ({"com_distance": -0.1}, "com_distance"),
        ({"damping": -0.01}, "damping"),
        ({"inertia": 1e-6}, "inertia"),
        ({"quadriceps_origin": (0.1, 0.2, 0.3)}, "quadriceps_origin"),
        ({"biceps_insertion": (float("nan"), 0.2)}, "biceps_insertion"),
        ({"ext1_anchor": "front"}, "ext1_anchor"),
        ({"biceps_origin": (0.08, 0.10), "biceps_insertion": (0.08, 0.25)}, "opposite sides"),
    ],
)
def test_bad_leg_parameters_name_the_field(kwargs, field):
    with pytest.raises(ValueError, match=field):
        LegParams(**kwargs)


def test_bad_body_parameters_name_the_field():
    with pytest.raises(ValueError, match="gravity"):
        BodyParams(gravity=-9.81)
    with pytest.raises(ValueError, match="right"):
        BodyParams(right={"mass": 1.0})
    with pytest.raises(ValueError, match="side"):
        BodyParams().leg("X")
    with pytest.raises(ValueError, match="muscle"):
        LEG.attachments("Q2")


def test_records_are_immutable():
    with pytest.raises(AttributeError):
        LEG.mass = 3.0


def test_the_hip_by_name_by_parameters_and_from_a_recordings_metadata():
    from reflexlite.bodies import make_body

    assert make_body("hip") == make_body(BodyParams()) == hip_body()
    body = BODIES["asymmetric"]
    metadata = BodyModel(body).describe()  # a recording's metadata["model"], as a saved file reads back
    assert BodyParams.from_dict(metadata["body"]) == body
    assert BodyModel("hip").describe() == BodyModel().describe()  # the hip's parameters in both
    with pytest.raises(ValueError, match="not the description of a BodyParams"):
        BodyParams.from_dict({"right": {"mass": 1.0}})
    with pytest.raises(ValueError, match="body must be one of hip, leg, got 'knee'"):
        make_body("knee")
