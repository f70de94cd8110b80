"""The check against a body's predicted table (``Prediction.check``)."""

import numpy as np
import pytest

from reflexlite.bodies import leg_body
from reflexlite.expected import predict


@pytest.fixture(scope="module")
def prediction():
    return predict(leg_body())


def _check(prediction, learned):
    return prediction.check(learned, prediction.motor_names, prediction.sensor_names)


def test_the_predicted_signs_pass_their_own_check(prediction):
    check = _check(prediction, prediction.signs)
    assert check.correct and check.basis == "prediction" and check.score == 1.0
    assert np.array_equal(check.expected, prediction.signs)


def test_a_flipped_firm_entry_is_wrong_and_an_either_entry_is_not_counted(prediction):
    learned = prediction.signs.copy()
    cols = prediction.length_columns()
    firm = [(i, j) for i in range(len(prediction.motor_names)) for j in cols
            if prediction.signs[i, j] != 0 and not prediction.either[i, j]]
    i, j = firm[0]
    learned[i, j] *= -1
    check = _check(prediction, learned)
    assert check.wrong_signs == 1 and not check.correct
    learned[i, j] = 0
    assert _check(prediction, learned).missing_connections == 1
    either = np.argwhere(prediction.either)
    if len(either):  # the default leg has none at the default margin; make one up to test the rule
        i, j = either[0]
    else:
        prediction = type(prediction)(**{**prediction.__dict__, "either": np.zeros_like(prediction.either)})
        prediction.either[firm[1]] = True
        i, j = firm[1]
    learned = prediction.signs.copy()
    learned[i, j] = -learned[i, j] if learned[i, j] else 1
    check = _check(prediction, learned)
    assert check.correct and check.either[i, j] and check.to_dict()["either"][i][j]


def test_a_motor_the_prediction_does_not_name_is_refused(prediction):
    with pytest.raises(ValueError, match="M_RQ"):
        prediction.expected().on(("M_RQ",), prediction.sensor_names)
