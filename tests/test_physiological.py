"""The physiological muscle law (reflexlite.muscles.physiological): curves at their key points,
continuity and monotonicity, the activation step response, the parameter record."""

import dataclasses
import math

import numpy as np
import pytest
from hip_oracle import path_length
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.integrate import solve_ivp

from reflexlite.bodies.hip import LegParams
from reflexlite.muscles.physiological import PhysiologicalParams
from reflexlite.muscles.physiological_law import (
    activation_rate,
    active_force_length,
    force_velocity,
    muscle_force,
    normalized_length,
    normalized_velocity,
    passive_force_length,
)

P = PhysiologicalParams()
L_OPT = P.optimal_path_length  # path length with the fibre at its optimal length
V_MAX = P.v_max * P.optimal_fiber_length  # m/s


def test_fmax_at_optimal_length_and_zero_velocity():
    assert muscle_force(1.0, L_OPT, 0.0, P) == pytest.approx(P.f_max, rel=1e-15)
    assert active_force_length(1.0, P) == 1.0 and force_velocity(0.0, P) == 1.0
    assert passive_force_length(1.0, P) == 0.0


def test_no_active_force_at_and_beyond_vmax():
    assert force_velocity(-1.0, P) == 0.0 and force_velocity(-3.0, P) == 0.0
    assert muscle_force(1.0, L_OPT, -V_MAX, P) == 0.0
    assert muscle_force(1.0, L_OPT, -2 * V_MAX, P) == 0.0


def test_hill_hyperbola_by_hand():
    # (1 + V) / (1 - V / 0.25) at V = -0.5: 0.5 / 3
    assert force_velocity(-0.5, P) == pytest.approx(1 / 6, rel=1e-12)
    assert normalized_velocity(-0.5 * V_MAX, P) == pytest.approx(-0.5)


def test_lengthening_plateau_within_the_literature_range():
    assert 1.4 <= P.eccentric_max <= 1.8
    v = np.linspace(0.0, 50.0, 2001)
    f = force_velocity(v, P)
    assert f[-1] == pytest.approx(P.eccentric_max, rel=1e-9)
    assert np.all(f <= P.eccentric_max) and np.all(f >= 1.0)


def _slope(f, x, h=1e-7):
    return (f(x + h) - f(x)) / h, (f(x) - f(x - h)) / h


def test_force_velocity_is_continuous_and_smooth_at_rest():
    def fv(v):
        return force_velocity(v, P)

    assert fv(1e-12) == pytest.approx(1.0, abs=1e-10) and fv(-1e-12) == pytest.approx(1.0, abs=1e-10)
    right, left = _slope(fv, 0.0)
    assert right == pytest.approx(left, rel=1e-5)
    assert left == pytest.approx(1 + 1 / P.fv_curvature, rel=1e-5)


@pytest.mark.parametrize(("curve", "lo", "hi"), [
    (force_velocity, -2.0, 5.0),
    (passive_force_length, 0.3, 2.0),
])
def test_monotone_non_decreasing(curve, lo, hi):
    x = np.linspace(lo, hi, 20001)
    assert np.all(np.diff(curve(x, P)) >= 0)


def test_active_force_length_peaks_at_the_optimum():
    x = np.linspace(0.3, 1.0, 5001)
    assert np.all(np.diff(active_force_length(x, P)) > 0)
    x = np.linspace(1.0, 2.0, 5001)
    assert np.all(np.diff(active_force_length(x, P)) < 0)
    assert active_force_length(np.array([0.5, 1.5]), P) == pytest.approx(math.exp(-0.25 / 0.45))


def test_passive_force_key_points_and_continuity():
    assert passive_force_length(0.7, P) == 0.0
    assert passive_force_length(1.0 + P.passive_strain, P) == pytest.approx(1.0, rel=1e-12)
    assert passive_force_length(1.0 + 1e-9, P) == pytest.approx(0.0, abs=1e-9)


def test_force_is_non_negative_and_activation_is_clipped():
    rng = np.random.default_rng(0)
    a = rng.uniform(-1, 2, 1000)
    length = rng.uniform(0.2, 0.6, 1000)
    speed = rng.uniform(-5, 5, 1000)
    f = muscle_force(a, length, speed, P)
    assert np.all(f >= 0) and np.all(np.isfinite(f))
    assert muscle_force(1.7, L_OPT, 0.0, P) == muscle_force(1.0, L_OPT, 0.0, P)
    assert muscle_force(-0.5, L_OPT, 0.0, P) == 0.0


def test_floats_and_arrays_agree():
    args = (0.3, 0.36, -0.05)
    scalar = muscle_force(*args, P)
    vector = muscle_force(*(np.full(3, x) for x in args), P)
    np.testing.assert_array_equal(vector, np.full(3, scalar))


def test_defaults_scaled_to_the_thesis_hip():
    leg = LegParams()
    hanging = float(path_length(leg.quadriceps_origin, leg.quadriceps_insertion, 0.0))
    assert hanging == pytest.approx(L_OPT)  # the fibre is at its optimal length with the leg hanging
    # a twitch moves the muscle by 1 to 2 cm: nearly full active force, little passive force
    for change in (-0.02, 0.02):
        norm = normalized_length(hanging + change, P)
        assert active_force_length(norm, P) > 0.98
        assert passive_force_length(norm, P) < 0.02
    assert 3.0 <= P.f_max <= 25.0  # the thesis's figures: a few N to about 20 N


def _step(u, a0, t_end):
    sol = solve_ivp(lambda t, a: [activation_rate(u, a[0], P)], (0.0, t_end), [a0],
                    rtol=1e-11, atol=1e-13, dense_output=True)
    return sol.sol


def test_activation_step_response_time_constants():
    rise = _step(1.0, 0.0, 0.1)
    for t in (P.tau_act / 2, P.tau_act, 3 * P.tau_act):
        assert rise(t)[0] == pytest.approx(1.0 - math.exp(-t / P.tau_act), abs=1e-8)
    fall = _step(0.0, 1.0, 0.3)
    for t in (P.tau_deact / 2, P.tau_deact, 3 * P.tau_deact):
        assert fall(t)[0] == pytest.approx(math.exp(-t / P.tau_deact), abs=1e-8)
    # the time constant read off the response: time to reach 1 - 1/e of the way
    times = np.linspace(0, 0.1, 100001)
    assert times[np.argmax(rise(times)[0] >= 1 - math.exp(-1))] == pytest.approx(P.tau_act, abs=2e-6)


def test_activation_rate_is_continuous_and_clips_excitation():
    assert activation_rate(0.4, 0.4, P) == 0.0
    assert activation_rate(0.4 + 1e-12, 0.4, P) > 0 > activation_rate(0.4 - 1e-12, 0.4, P)
    assert activation_rate(2.0, 0.5, P) == activation_rate(1.0, 0.5, P) == pytest.approx(50.0)
    assert activation_rate(-1.0, 0.5, P) == activation_rate(0.0, 0.5, P) == pytest.approx(-12.5)


@pytest.mark.parametrize(("field", "bad"), [("f_max", 0.0), ("optimal_fiber_length", -0.1), ("v_max", float("nan")),
                                            ("tau_act", 0.0), ("tau_deact", -1.0), ("tendon_slack_length", -0.01),
                                            ("eccentric_max", 1.0), ("fl_width", "wide"), ("passive_strain", True)])
def test_params_are_validated(field, bad):
    with pytest.raises(ValueError, match=field):
        PhysiologicalParams(**{field: bad})


def test_params_are_frozen_and_named():
    with pytest.raises(dataclasses.FrozenInstanceError):
        P.f_max = 3.0
    assert P.name == "physiological" and PhysiologicalParams(f_max=3).f_max == 3.0


@settings(max_examples=60, deadline=None)
@given(
    curvature=st.floats(0.1, 1.0), eccentric=st.floats(1.2, 2.0),
    tau_act=st.floats(0.005, 0.06), tau_deact=st.floats(0.005, 0.1),
)
def test_shape_properties_hold_for_any_valid_parameters(curvature, eccentric, tau_act, tau_deact):
    p = PhysiologicalParams(fv_curvature=curvature, eccentric_max=eccentric, tau_act=tau_act, tau_deact=tau_deact)
    v = np.linspace(-1.5, 10.0, 4001)
    f = force_velocity(v, p)
    assert np.all(np.diff(f) >= -1e-15) and f[0] == 0.0 and np.all(f <= eccentric + 1e-12)
    right, left = _slope(lambda x: force_velocity(x, p), 0.0)
    assert right == pytest.approx(left, rel=1e-4)
    assert activation_rate(1.0, 0.0, p) == pytest.approx(1.0 / tau_act)
    assert activation_rate(0.0, 1.0, p) == pytest.approx(-1.0 / tau_deact)
