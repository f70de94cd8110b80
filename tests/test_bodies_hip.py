"""The thesis's hip as an instance of the planar body: the same dynamics as BodyModel."""

from dataclasses import replace

import numpy as np
import pytest
from hip_oracle import path_length

from reflexlite.bodies import hip_body
from reflexlite.bodies.hip import HIP, BodyParams, LegParams
from reflexlite.model import BodyModel
from reflexlite.model.ode import limb_rhs
from reflexlite.muscles import EccerobotParams, HillParams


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
