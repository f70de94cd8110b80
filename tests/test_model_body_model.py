"""Every muscle model on a body other than the hip: the physiological muscle on the six-muscle leg."""

import numpy as np
import pytest

from reflexlite import simulate
from reflexlite.bodies import leg_body
from reflexlite.model import BodyModel
from reflexlite.muscles import PhysiologicalParams
from reflexlite.muscles.physiological_law import normalized_length
from reflexlite.simulation.schedule import Schedule


def test_the_physiological_muscle_is_refused_on_the_leg_unless_fitted_to_its_paths():
    with pytest.raises(ValueError, match="fit_to_path"):
        BodyModel(leg_body(), PhysiologicalParams())
    with pytest.raises(ValueError, match="fit_to_path"):
        PhysiologicalParams(fit_to_path="yes")


def test_fitted_physiological_muscles_sit_at_their_optimal_length_when_hanging():
    body = leg_body()
    model = BodyModel(body, PhysiologicalParams(fit_to_path=True))
    for side, limb in body.limbs:
        hanging = limb.hanging_lengths(body.gravity)
        for m in limb.muscle_names:
            law = PhysiologicalParams(fit_to_path=True).bind(hanging[m])
            assert normalized_length(hanging[m], law.params) == pytest.approx(1.0, abs=1e-12)
            assert law.params.optimal_path_length == pytest.approx(hanging[m], rel=1e-12)
    assert model.n_states == 2 * (2 * 2) + 12  # two legs of two joints; one activation per leg muscle


def test_a_physiological_twitch_on_the_leg_activates_and_shortens_its_muscle():
    model = BodyModel(leg_body(), PhysiologicalParams(fit_to_path=True))
    schedule = Schedule.from_segments([(0.5, {}), (0.5, {"RKE": 2.0}), (0.5, {})], actuators=model.names.actuators)
    rec = simulate(model, schedule, extra=("actuator",))
    length, act = rec.channel("L_RKE"), rec.channel("act_RKE")
    before, during = rec.time < 0.5, (rec.time > 0.5) & (rec.time <= 1.0)
    assert np.all(act[before] == 0.0) and act[during].max() > 0.1
    assert length[during].min() < length[before].min() - 1e-3  # shortens by more than a millimetre
    np.testing.assert_allclose(rec.channel("L_LKE"), rec.channel("L_LKE")[0], rtol=0, atol=1e-9)  # still


def test_static_stiffness_is_the_slope_of_the_static_torque():
    # the hip against the frozen oracle's own static torque: gravity's m g c plus the relaxed
    # muscles' passive springs (the external muscles' 0.3 m arms make them count: 0.18 N m/rad);
    # symmetric and positive on the two-joint leg
    from hip_oracle import OracleHipModel

    model, oracle = BodyModel(), OracleHipModel()
    a, h = np.zeros(8), 1e-5
    K = model.static_stiffness("R", 0.0)
    slope = -(oracle.static_torque("R", h, a) - oracle.static_torque("R", -h, a)) / (2 * h)
    assert K.shape == (1, 1) and K[0, 0] == pytest.approx(slope, rel=1e-6)
    gravity = 9.81 * model.body_params.right.gravity_stiffness_per_g
    assert gravity < K[0, 0] < 1.1 * gravity
    legs = BodyModel("leg")
    q = legs.rest_state()[list(legs.limb_states[0][:2])]
    K = legs.static_stiffness("R", q)
    np.testing.assert_allclose(K, K.T, atol=1e-6 * np.abs(K).max())
    assert np.all(np.linalg.eigvalsh(K) > 0)
