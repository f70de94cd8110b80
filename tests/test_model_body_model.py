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
