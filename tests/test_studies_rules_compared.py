"""Rules compared on one recording: the delayed and noisy variants, the scores, the cached study."""

from pathlib import Path

import numpy as np
import pytest

from reflexlite import BodyModel, simulate
from reflexlite.experiments import ExperimentConfig
from reflexlite.protocol import ProtocolParams, learning_schedule
from reflexlite.recording import load_recording
from reflexlite.studies import run_study
from reflexlite.studies.rules_compared import compare_rules, delayed, with_sensor_noise

DATA = Path(__file__).parent / "data"


@pytest.fixture(scope="module")
def hill():
    plan = learning_schedule(ProtocolParams(n_smt=12), seed=0)
    return simulate(BodyModel(), plan.schedule)


def test_delayed_shifts_every_sensor(hill):
    late = delayed(hill, 3)
    np.testing.assert_array_equal(late.sensor[3:], hill.sensor[:-3])
    np.testing.assert_array_equal(late.sensor[:3], np.repeat(hill.sensor[:1], 3, axis=0))
    np.testing.assert_array_equal(late.motor, hill.motor)
    np.testing.assert_array_equal(delayed(hill, 0).sensor, hill.sensor)
    with pytest.raises(ValueError, match="samples"):
        delayed(hill, -1)


def test_sensor_noise_is_relative_to_each_range_and_seeded(hill):
    noisy = with_sensor_noise(hill, 0.01, np.random.default_rng(5))
    residual = noisy.sensor - hill.sensor
    np.testing.assert_allclose(residual.std(axis=0) / np.ptp(hill.sensor, axis=0), 0.01, rtol=0.05)
    again = with_sensor_noise(hill, 0.01, np.random.default_rng(5))
    np.testing.assert_array_equal(again.sensor, noisy.sensor)
    np.testing.assert_array_equal(with_sensor_noise(hill, 0.0, np.random.default_rng(5)).sensor, hill.sensor)
    with pytest.raises(ValueError, match="rng"):
        with_sensor_noise(hill, 0.01, 5)


def test_compare_rules_scores_every_rule_and_condition(hill):
    out = compare_rules(hill, "hill", rest_until=20.0, seed=0, delays=(2,), noise=(0.01,))
    assert list(out) == ["as recorded", "delay 2", "noise 0.01"]
    for condition in out.values():
        assert set(condition) == {"thesis", "differential", "hebbian"}
    for rule, s in out["as recorded"].items():
        assert s["correct"] and s["score"] == 1.0 and s["selectivity"] == 1.0, rule
        assert s["signed_selectivity"] == 1.0
    # seeded: the same call, the same numbers
    assert compare_rules(hill, "hill", rest_until=20.0, seed=0, noise=(0.01,)) == {
        k: out[k] for k in ("as recorded", "noise 0.01")}


def test_the_thesis_rules_fragility_shows_on_the_mujoco_hip():
    rec = load_recording(DATA / "mujoco_hip_after_seed0.csv")
    out = compare_rules(rec, "physiological", rest_until=20.0, delays=(2,))
    thesis, differential = out["as recorded"]["thesis"], out["as recorded"]["differential"]
    assert thesis["wrong_signs"] == 5 and thesis["score"] == pytest.approx(27 / 32)
    assert thesis["selectivity"] == 1.0  # it finds the right connections, with wrong signs
    assert thesis["signed_selectivity"] < 1.0
    assert differential["correct"] and out["delay 2"]["thesis"]["correct"]


def test_rule_comparison_study_is_cached(tmp_path):
    config = ExperimentConfig(protocol=ProtocolParams(n_smt=8, smt_wait=10.0))
    first = run_study(config, [1], function="rule_comparison", cache=tmp_path, delays=[1])
    assert first[0]["seed"] == 1 and set(first[0]["conditions"]) == {"as recorded", "delay 1"}
    files = list(tmp_path.glob("*.json"))
    assert len(files) == 1
    assert run_study(config, [1], function="rule_comparison", cache=tmp_path, delays=[1]) == first


def test_first_window_is_the_closed_loops_first(hill):
    from reflexlite.experiments import reflex_test
    from reflexlite.protocol import reflex_stimulus
    from reflexlite.studies.rules_compared import first_window, fit_rule

    config = ExperimentConfig()
    model = config.model()
    learner = fit_rule(hill, "thesis", rest_until=20.0)
    stretch = simulate(model, reflex_stimulus("RQ", amplitude=2.0))
    window = first_window(learner, stretch)
    closed = reflex_test(model, learner, config, "RQ")
    assert window.time == closed.windows[0].time
    np.testing.assert_allclose(window.command, closed.windows[0].command, rtol=1e-6)
    # the gain scales the window and nothing else
    half = first_window(learner, stretch, gain=0.5)
    np.testing.assert_allclose(half.contributions, 0.5 * window.contributions, rtol=1e-12)


def test_first_reflexes_matches_every_rules_first_command():
    from reflexlite.studies import first_reflexes

    config = ExperimentConfig(protocol=ProtocolParams(n_smt=8, smt_wait=10.0))
    record = first_reflexes(config, 0, muscles=("RQ", "LB"), matched=("RQ",))
    rules = record["rules"]
    assert set(rules) == {"thesis", "differential", "hebbian"} and set(rules["thesis"]) == {"RQ", "LB"}
    first = rules["thesis"]["RQ"]["command"]
    for rule, by_muscle in rules.items():
        rq = by_muscle["RQ"]
        assert rq["force_part"] + rq["length_part"] == pytest.approx(rq["command"])
        assert rq["test"]["activations"][0] == pytest.approx(first, rel=1e-6), rule
        assert "test" not in by_muscle["LB"]
    assert rules["thesis"]["RQ"]["gain"] == 1.0
