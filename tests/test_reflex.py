"""The reflex controller (eq. 10): averaging, holding, idling, force ablation."""

from types import SimpleNamespace

import numpy as np
import pytest

from reflexlite.reflex import ReflexController

SENSORS = ("F_A", "L_A")


def fake_learner(q, low=(-1.0, -1.0), high=(1.0, 1.0), scale=(10.0, 2.0)):
    return SimpleNamespace(
        Q_=np.asarray(q, dtype=float), motor_names_=("M_A",), sensor_names_=SENSORS,
        noise_min_=np.array(low), noise_max_=np.array(high), derivative_scale_=np.array(scale),
    )


def run(controller, rows):
    return np.array([controller(k * 0.1, np.asarray(r, dtype=float))[0] for k, r in enumerate(rows)])


def test_idle_until_a_derivative_leaves_its_band():
    c = ReflexController(fake_learner([[0.0, 1.0]]), 10.0, sensor_names=SENSORS, motor_names=("M_A",))
    # length creeping at 0.5/s: inside the band [-1, 1]
    out = run(c, [[0, 0.05 * k] for k in range(20)])
    assert np.all(out == 0)


def test_five_sample_average_then_hold():
    c = ReflexController(fake_learner([[0.0, 0.5]]), 10.0, sensor_names=SENSORS, motor_names=("M_A",))
    # length ramps at 4/s from sample 1 on, i.e. derivative 4 (outside the band)
    rows = [[0, 0.0]] + [[0, 0.4 * k] for k in range(1, 16)]
    out = run(c, rows)
    # window: samples 1..5 -> command at sample 5: Q * mean(dS) / scale = 0.5 * 4 / 2 = 1
    assert np.all(out[:5] == 0)
    assert out[5] == pytest.approx(1.0)
    assert np.all(out[5:10] == out[5])  # held for five samples
    assert out[10] == pytest.approx(1.0)


def test_quiet_window_sends_it_back_to_idle():
    c = ReflexController(fake_learner([[0.0, 1.0]]), 10.0, sensor_names=SENSORS, motor_names=("M_A",))
    rows = [[0, 0.0]] + [[0, 0.4 * k] for k in range(1, 6)] + [[0, 2.0]] * 10
    out = run(c, rows)
    assert out[5] > 0
    assert np.all(out[10:] == 0)


def test_force_ablation_drops_force_columns_only():
    learner = fake_learner([[-1.0, 0.0]])
    rows = [[0, 0]] + [[3.0 * k, 0] for k in range(1, 8)]  # force rising at 30/s
    with_force = run(ReflexController(learner, 10.0, sensor_names=SENSORS, motor_names=("M_A",)), rows)
    without = run(ReflexController(learner, 10.0, use_force=False, sensor_names=SENSORS, motor_names=("M_A",)),
                  rows)
    assert with_force[5] == pytest.approx(-1.0 * 30 / 10)
    assert np.all(without == 0)


def test_gain_scales_commands_and_reset_forgets():
    learner = fake_learner([[0.0, 0.5]])
    rows = [[0, 0.0]] + [[0, 0.4 * k] for k in range(1, 7)]
    c = ReflexController(learner, 10.0, gain=3.0, sensor_names=SENSORS, motor_names=("M_A",))
    first = run(c, rows)
    assert first[5] == pytest.approx(3.0)
    c.reset()
    np.testing.assert_array_equal(run(c, rows), first)


def test_bad_controller_input():
    with pytest.raises(ValueError, match="fitted"):
        ReflexController(object(), 20.0)
    with pytest.raises(ValueError, match="window"):
        ReflexController(fake_learner([[0, 1]]), 20.0, window=0, sensor_names=SENSORS, motor_names=("M_A",))
    with pytest.raises(ValueError, match="sample_rate"):
        ReflexController(fake_learner([[0, 1]]), -1.0, sensor_names=SENSORS, motor_names=("M_A",))
    with pytest.raises(ValueError, match="L_A"):
        ReflexController(fake_learner([[0, 1]]), 20.0, sensor_names=("F_A",), motor_names=("M_A",))
    with pytest.raises(ValueError, match="M_B"):
        ReflexController(fake_learner([[0, 1]]), 20.0, sensor_names=SENSORS, motor_names=("M_B",))
