"""The body's predicted connectivity: hand-computable cases, limits, the nonlinear twitch, and the check
of a learned table against it.
"""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from reflexlite.bodies import PELVIS, Joint, MusclePath, PlanarBody, Segment, hip_body, leg_body, leg_limb
from reflexlite.bodies.hip import HIP
from reflexlite.bodies.leg import LEG_PATHS
from reflexlite.expected import learner_window, linearize, predict, pulse_response
from reflexlite.expected.thesis import thesis_table
from reflexlite.model import BodyModel

G = 9.81


@pytest.fixture(scope="module")
def prediction():
    return predict(leg_body())


def _check(prediction, learned):
    return prediction.check(learned, prediction.motor_names, prediction.sensor_names)


@pytest.mark.parametrize("muscle", ["hill", "eccerobot"])
@pytest.mark.parametrize("amplitude", [None, 2.0], ids=["linear", "twitch"])
def test_hip_prediction_is_the_thesis_table(muscle, amplitude):
    p = predict(hip_body(), muscle, amplitude=amplitude)
    assert p.motor_names == HIP.motor_names
    assert p.sensor_names == HIP.sensor_names
    np.testing.assert_array_equal(p.signs, thesis_table(muscle).on(HIP.motor_names, HIP.sensor_names).signs)
    assert not p.either.any()


def _step(t, f, M, K, D):
    # response of M x'' + D x' + K x = f (a step at t = 0) from rest, underdamped
    w = np.sqrt(K / M)
    zeta = D / (2 * np.sqrt(K * M))
    wd = w * np.sqrt(1 - zeta**2)
    t = np.maximum(t, 0.0)
    decay = np.exp(-zeta * w * t)
    x = f / K * (1 - decay * (np.cos(wd * t) + zeta * w / wd * np.sin(wd * t)))
    v = f / (M * wd) * decay * np.sin(wd * t)
    return x, v


def test_one_joint_pulse_response_is_the_damped_oscillator_formula():
    limb = hip_body().limb("R")
    lin = linearize(BodyModel(PlanarBody((("R", limb),), gravity=G)), "R")
    M, K, D = lin.M[0, 0], lin.K[0, 0], lin.D[0, 0]
    r = lin.moment_arm("Q")
    t = np.array([0.0, 0.1, 0.5, 0.9, 3.0])
    dq, ddq = pulse_response(lin, r, 0.5, t)
    x1, v1 = _step(t, r[0], M, K, D)
    x2, v2 = _step(t - 0.5, r[0], M, K, D)
    on = t > 0.5  # after the pulse: the step minus a delayed step
    np.testing.assert_allclose(dq[:, 0], x1 - on * x2, rtol=1e-9, atol=1e-15)
    np.testing.assert_allclose(ddq[:, 0], v1 - on * v2, rtol=1e-9, atol=1e-15)
    # by hand: a 1 N pull on Q flexes the hip (r_Q > 0): Q shortens, B lengthens over the twitch
    assert r[0] > 0 and dq[2, 0] > 0


def test_short_pulses_reduce_to_the_inertial_signs():
    body = leg_body()
    limb = body.limb("R")
    lin = linearize(BodyModel(PlanarBody((("R", limb),), gravity=G)), "R")
    g = lin.grad[:6]
    T = 1e-3
    inertial = -(g @ np.linalg.solve(lin.M, g.T)) * T**2 / 2  # [j, i]
    for i in range(6):
        dq, _ = pulse_response(lin, -g[i], T, [T])
        np.testing.assert_allclose(g @ dq[0], inertial[:, i], rtol=2e-3)
    for duration in (0.02, 0.1):
        assert predict(body, duration=duration).short_pulse_differences() == 0
    p = predict(body)  # the thesis's twitch: gravity and the knee spring have acted
    assert p.short_pulse_differences() > 0
    cols = p.length_columns()
    assert np.all(np.diag(p.signs[:, cols]) == 1) and np.all(np.diag(p.short_pulse[:, cols]) == 1)


@pytest.mark.slow
@pytest.mark.parametrize("muscle", ["hill", "eccerobot"])
def test_linear_prediction_agrees_with_the_thesis_twitch_on_the_default_leg(muscle):
    body = leg_body()
    linear, twitch = predict(body, muscle), predict(body, muscle, amplitude=2.0)
    firm = ~(linear.either | twitch.either)
    np.testing.assert_array_equal(linear.signs[firm], twitch.signs[firm])


def test_other_limbs_are_unconnected_and_force_signs_follow_the_muscle_model():
    body = leg_body()
    hill, ecc = predict(body, "hill"), predict(body, "eccerobot")
    for p in (hill, ecc):
        assert np.all(p.signs[~p.same_limb] == 0) and not p.either[~p.same_limb].any()
        assert p.same_limb.sum() == 2 * 6 * 12
    n = len(hill.motor_names)
    f_cols = np.arange(n)
    own = hill.signs[np.arange(n), f_cols]
    assert np.all(own == -1) and np.all(ecc.signs[np.arange(n), f_cols] == -1)
    others = hill.same_limb[:, :n] & ~np.eye(n, dtype=bool)
    assert np.all(hill.signs[:, :n][others] == 0)  # the Hill muscle is back-drivable
    # an ECCEROBOT cord's force follows its length: stretched, it pulls harder (inhibitory)
    firm = others & ~ecc.either[:, :n]
    np.testing.assert_array_equal(ecc.signs[:, :n][firm], ecc.signs[:, n:][firm])


def test_small_responses_are_either():
    # a hip flexor with a 1 mm moment arm hardly changes length: its column is "either"
    paths = dict(LEG_PATHS, HF=MusclePath(((PELVIS, (0.001, 0.15)), ("thigh", (0.001, 0.12)))))
    p = predict(PlanarBody((("R", leg_limb(paths=paths)),)))
    col = p.sensor_names.index("L_RHF")
    assert p.either[:, col].all()
    others = [j for j in p.length_columns() if j != col]
    assert not p.either[1:, others].any()  # every other muscle's response is clear
    assert "?" in p.table()


def test_compare_counts_disagreements_outside_either():
    paths = dict(LEG_PATHS, HF=MusclePath(((PELVIS, (0.001, 0.15)), ("thigh", (0.001, 0.12)))))
    body = PlanarBody((("R", leg_limb(paths=paths)),))
    p = predict(body)
    assert p.compare(p.signs)["correct"]
    learned = p.signs.astype(float) * 0.3
    learned[p.either] = -learned[p.either]  # either: anything goes
    assert p.compare(learned)["correct"]
    firm = np.argwhere(~p.either & (p.signs != 0))
    zero = np.argwhere(~p.either & (p.signs == 0))
    bad = learned.copy()
    bad[tuple(firm[0])] *= -1
    bad[tuple(firm[1])] = 0.0
    bad[tuple(zero[0])] = 0.2
    assert p.compare(bad) == {"wrong_signs": 1, "missing": 1, "false": 1, "correct": False}
    with pytest.raises(ValueError, match="shape"):
        p.compare(np.zeros((2, 2)))


def test_the_learner_window_and_its_lag():
    assert learner_window(0.5, 1, 20.0) == (0.0, 0.5)
    assert learner_window(0.5, 0, 20.0) == (0.0, pytest.approx(0.45))
    assert learner_window(0.5, 3, 20.0) == (pytest.approx(0.1), pytest.approx(0.6))
    # past lag 1 the window holds the force's fall, not its rise: the sign flips (the learner's fragility)
    p = predict(hip_body(), lag=2)
    assert p.signs[0, p.sensor_names.index("F_RQ")] == +1


def test_a_body_by_name_or_parameters_is_the_body_itself():
    assert predict("hip").signs.tolist() == predict(hip_body()).signs.tolist()


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"body": "knee"}, "body must be one of hip, leg, got 'knee'"),
        ({"body": 3}, "body must be a body name"),
        ({"muscle": "spring"}, "muscle must be one of"),
        ({"duration": 0.0}, "duration"),
        ({"lag": -1}, "lag"),
        ({"margin": 1.5}, "margin"),
        ({"force_floor": 0.5}, "force_floor"),
        ({"amplitude": -2.0}, "amplitude"),
    ],
)
def test_bad_arguments_are_rejected(kwargs, match):
    kwargs = {"body": hip_body(), **kwargs}
    with pytest.raises(ValueError, match=match):
        predict(kwargs.pop("body"), **kwargs)


# -- random legs ----------------------------------------------------------------------------


@st.composite
def random_leg(draw):
    """A two-segment leg with a random subset (>= 2) of the six muscles at random anatomical points."""
    f = lambda lo, hi: draw(st.floats(lo, hi))
    l1, l2 = f(0.3, 0.5), f(0.3, 0.5)
    thigh = Segment("thigh", l1, f(0.6, 2.0), f(0.35, 0.55) * l1)
    shank = Segment("shank", l2, f(0.3, 1.2), f(0.35, 0.65) * l2)
    hip = Joint("hip", damping=f(0.01, 0.1))
    knee = Joint("knee", damping=f(0.01, 0.1), stiffness=f(0.0, 2.0), rest_angle=f(-0.5, 0.0))

    def via():
        return ("thigh", (f(0.03, 0.06), l1 - f(0.01, 0.04)))

    points = {
        "HF": ((PELVIS, (f(0.03, 0.08), f(0.05, 0.2))), ("thigh", (f(0.02, 0.07), f(0.08, 0.25)))),
        "HE": ((PELVIS, (-f(0.03, 0.08), f(0.0, 0.15))), ("thigh", (-f(0.02, 0.07), f(0.08, 0.25)))),
        "KE": (("thigh", (f(0.02, 0.05), f(0.1, 0.25))), via(), ("shank", (f(0.03, 0.06), f(0.04, 0.12)))),
        "KF": (("thigh", (-f(0.02, 0.05), f(0.15, 0.3))), ("shank", (-f(0.02, 0.05), f(0.04, 0.12)))),
        "RF": ((PELVIS, (f(0.03, 0.07), f(0.0, 0.1))), via(), ("shank", (f(0.03, 0.06), f(0.04, 0.12)))),
        "HAM": ((PELVIS, (-f(0.03, 0.08), -f(0.0, 0.05))), ("shank", (-f(0.02, 0.05), f(0.04, 0.12)))),
    }
    keep = draw(st.lists(st.sampled_from(list(points)), min_size=2, max_size=6, unique=True))
    paths = {m: MusclePath(points[m]) for m in points if m in keep}
    return PlanarBody((("R", leg_limb(thigh, shank, hip, knee, paths=paths, stretches={})),), name="random leg")


@settings(max_examples=40, deadline=None)
@given(random_leg())
def test_short_pulse_limit_holds_on_random_legs(body):
    p = predict(body, duration=0.01)
    assert p.short_pulse_differences(count_either=False) == 0


@pytest.mark.slow
@settings(max_examples=15, deadline=None)
@given(random_leg())
def test_a_weak_twitch_follows_the_linear_prediction_on_random_legs(body):
    # the nonlinear limb and Hill muscles, driven softly (0.01 N), against the exact linear response
    linear, twitch = predict(body), predict(body, amplitude=0.01 / 3.0)
    cols = linear.length_columns()
    firm = ~(linear.either[:, cols] | twitch.either[:, cols])
    np.testing.assert_array_equal(linear.signs[:, cols][firm], twitch.signs[:, cols][firm])
    np.testing.assert_allclose(twitch.response[:, cols], linear.response[:, cols] * 0.01, rtol=0.02,
                               atol=2e-3 * np.max(np.abs(linear.response[:, cols])) * 0.01)


@pytest.mark.slow
@pytest.mark.parametrize("amplitude", [None, 2.0], ids=["linear", "twitch"])
def test_per_entry_lags_predict_each_entry_at_its_own_window(amplitude):
    body = leg_body()
    one = predict(body, amplitude=amplitude)
    shape = one.signs.shape
    same = predict(body, amplitude=amplitude, lag=np.ones(shape, dtype=int))
    np.testing.assert_array_equal(same.signs, one.signs)
    np.testing.assert_allclose(same.response, one.response, rtol=1e-12, atol=1e-15)
    lags = np.ones(shape, dtype=int)
    i, j = one.motor_names.index("M_RKE"), one.sensor_names.index("L_RHAM")
    lags[i, j] = 5
    mixed = predict(body, amplitude=amplitude, lag=lags)
    late = predict(body, amplitude=amplitude, lag=5)
    assert mixed.response[i, j] == pytest.approx(late.response[i, j], rel=1e-9)
    assert mixed.signs[i, j] == -one.signs[i, j]  # the window on the swing back reads the opposite sign
    rest = np.ones(shape, dtype=bool)
    rest[i, j] = False
    np.testing.assert_array_equal(mixed.signs[rest], one.signs[rest])
    with pytest.raises(ValueError, match="lag must be"):
        predict(body, lag=np.ones((2, 2), dtype=int))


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
