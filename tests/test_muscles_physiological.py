"""The physiological muscle: its law's curves at their key points, and in the model (the extension point,
the core's physics tests with it).
"""

import dataclasses
import math

import numpy as np
import pytest
from hip_oracle import path_length
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.integrate import solve_ivp

from reflexlite import BodyModel, simulate
from reflexlite.bodies.hip import HIP, BodyParams, LegParams
from reflexlite.muscles import MUSCLE_MODELS, PhysiologicalParams, muscle_params
from reflexlite.muscles.physiological import muscle_kernel
from reflexlite.muscles.physiological_law import (
    activation_rate,
    active_force_length,
    excitation,
    force_velocity,
    muscle_force,
    normalized_length,
    normalized_velocity,
    passive_energy,
    passive_force_length,
)
from reflexlite.simulation.schedule import Schedule

P = PhysiologicalParams()
L_OPT = P.optimal_path_length  # path length with the fibre at its optimal length
V_MAX = P.v_max * P.optimal_fiber_length  # m/s


TWITCHES = Schedule.from_segments(
    [(1.0, {}), (0.5, {"RQ": 2.0}), (6.0, {}), (0.5, {"LB": 2.0}), (6.0, {}), (0.5, {"RB": 2.0}), (4.0, {})]
)


def _states(rec, model):
    return np.vstack([rec.channel(n) for n in model.state_names])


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


def test_registered_and_bound_through_the_extension_point():
    assert MUSCLE_MODELS["physiological"] is PhysiologicalParams
    assert muscle_params("physiological", f_max=10.0) == PhysiologicalParams(f_max=10.0)
    model = BodyModel(muscle=P)
    assert model.muscle_name == "physiological"
    assert model.state_names[4:] == ("act_RQ", "act_RB", "act_LQ", "act_LB")
    assert model.describe()["muscle"]["excitation_gain"] == P.excitation_gain
    np.testing.assert_array_equal(model.rest_state(), np.zeros(8))


def test_bind_refuses_a_path_far_from_the_optimal_length():
    with pytest.raises(ValueError, match="tendon_slack_length"):
        P.bind(0.60)  # fibre at 2 optimal lengths
    assert P.bind(0.35).initial_state() == (0.0,)


def test_command_to_excitation():
    assert excitation(2.0, P) == pytest.approx(0.15)  # the thesis's twitch
    assert excitation(-3.0, P) == 0.0 and excitation(100.0, P) == 1.0
    # per unit of command, the Hill muscle's force_gain of isometric force
    assert P.f_max * P.excitation_gain == pytest.approx(1.5)


def test_kernel_agrees_with_the_array_law():
    rng = np.random.default_rng(1)
    for _ in range(300):
        command = float(rng.choice([0.0, rng.uniform(-2, 12)]))
        length = float(rng.uniform(0.2, 0.55))
        speed = float(rng.choice([0.0, rng.uniform(-4, 4)]))
        act = float(rng.choice([0.0, rng.uniform(0, 1)]))
        y, dy = [0.0, act], [0.0, 0.0]
        force = muscle_kernel(P, command, 1)(length, speed, y, dy)
        assert force == pytest.approx(float(muscle_force(act, length, speed, P)), rel=1e-13, abs=1e-13)
        rate = float(activation_rate(excitation(command, P), act, P))
        assert dy[1] == pytest.approx(rate, rel=1e-13, abs=1e-13)
        assert dy[0] == 0.0  # writes its own state only


def test_passive_energy_is_the_potential_of_the_passive_force():
    length = np.linspace(0.30, 0.50, 2001)
    h = 1e-7
    numeric = (passive_energy(length + h, P) - passive_energy(length - h, P)) / (2 * h)
    np.testing.assert_allclose(numeric, P.f_max * passive_force_length((length - 0.10) / 0.25, P), atol=1e-6)
    assert np.all(passive_energy(length[length <= 0.35], P) == 0.0)


def _undamped():
    leg = LegParams(damping=0.0)
    return BodyModel(BodyParams(leg, leg), P)


@pytest.mark.slow
@pytest.mark.parametrize(("method", "rtol", "bound"), [("DOP853", 1e-12, 1e-7), (None, None, 1e-3)])
def test_zero_activation_undamped_body_conserves_energy(method, rtol, bound):
    # Gravity, the legs' passive elements and the external Hill muscles' springs:
    # all conservative. The right leg swings over the kink of the passive curve at
    # q = 0 (fibres at their optimal length), the left spins through it.
    # Measured drift over 60 s: 2.7e-4 at the default tolerances, 1.3e-8 with DOP853 at rtol 1e-12
    # (not less: the passive force has a kink at the optimal length, which the step control cannot see).
    model = _undamped()
    y0 = model.rest_state()
    y0[0], y0[2], y0[3] = 0.3, -0.2, 0.5
    rec = simulate(model, Schedule.constant(60.0), initial_state=y0, method=method, rtol=rtol,
                   atol=None if rtol is None else 1e-13, extra=("kinematics", "actuator"))
    energy = model.mechanical_energy(_states(rec, model))
    passive = sum(passive_energy(rec.channel(f"L_{m}"), P) for m in ("RQ", "RB", "LQ", "LB"))
    assert passive.max() > 0.01 * energy[0]  # the passive elements take part
    assert np.all(rec.channel("act_RQ") == 0.0)
    drift = np.max(np.abs(energy - energy[0])) / energy[0]
    assert drift < bound


def test_joint_damping_dissipates():
    model = BodyModel(muscle=P)
    y0 = model.rest_state()
    y0[0] = 0.3
    rec = simulate(model, Schedule.constant(10.0), initial_state=y0, extra=("kinematics", "actuator"),
                   method="DOP853", rtol=1e-10, atol=1e-12)
    energy = model.mechanical_energy(_states(rec, model))
    assert np.all(np.diff(energy) < 1e-9) and energy[-1] < 0.5 * energy[0]


def test_converges_as_rtol_tightens():
    # Measured against DOP853 at rtol 1e-12: force errors 1.3e-4, 5.1e-6, 3.4e-9 N and
    # length errors 1.0e-5, 3.1e-7, 2.5e-10 m at odeint rtol 1e-4, 1e-6 (the default), 1e-9.
    model = BodyModel(muscle=P)
    ref = simulate(model, TWITCHES, method="DOP853", rtol=1e-12, atol=1e-13)
    errors = []
    for rtol, atol in ((1e-4, 1e-7), (None, None), (1e-9, 1e-12)):
        d = np.abs(simulate(model, TWITCHES, rtol=rtol, atol=atol).sensor - ref.sensor)
        errors.append((d[:, :4].max(), d[:, 4:].max()))
    (f4, l4), (f_default, l_default), (f9, l9) = errors
    assert f4 > 10 * f_default > 100 * f9 and l4 > 10 * l_default > 100 * l9
    assert f_default < 5e-5 and l_default < 2e-6  # the default's stated accuracy


def test_activation_time_constants_in_the_simulated_force():
    # A leg too heavy to move in 0.8 s: the fibre stays at its optimal length at
    # rest, so F = F_max a(t); a step of the command rises with tau_act, its
    # release decays with tau_deact.
    leg = LegParams(inertia=1e5)
    model = BodyModel(BodyParams(leg, leg), P)
    rec = simulate(model, Schedule.from_segments([(0.1, {}), (0.3, {"RQ": 4.0}), (0.4, {})]), sample_rate=1000.0,
                   extra=("kinematics",))
    t, force = rec.time, rec.channel("F_RQ")
    assert np.abs(rec.channel("q_R")).max() < 1e-5
    held = P.f_max * excitation(4.0, P)
    rise = (t > 0.1) & (t < 0.15)
    tau_rise = -1.0 / np.polyfit(t[rise] - 0.1, np.log(1.0 - force[rise] / held), 1)[0]
    fall = (t > 0.4) & (t < 0.55)
    at_release = force[np.searchsorted(t, 0.4)]
    tau_fall = -1.0 / np.polyfit(t[fall] - 0.4, np.log(force[fall] / at_release), 1)[0]
    assert tau_rise == pytest.approx(P.tau_act, rel=1e-4)
    assert tau_fall == pytest.approx(P.tau_deact, rel=1e-4)
    assert at_release == pytest.approx(held, rel=1e-5)
    # a time constant read off directly: 1 - 1/e of the way after tau_act
    k = np.searchsorted(t, 0.1 + P.tau_act)
    assert force[k] / held == pytest.approx(1 - math.exp(-1), abs=1e-4)


def test_a_twitch_has_the_thesis_magnitudes():
    rec = simulate(BodyModel(muscle=P), TWITCHES)
    rq = rec.time < 7.0
    dl_q = rec.channel("L_RQ")[rq] - rec.channel("L_RQ")[0]
    dl_b = rec.channel("L_RB")[rq] - rec.channel("L_RB")[0]
    assert 0.01 <= -dl_q.min() <= 0.02  # measured 1.5 cm
    assert 0.005 <= dl_b.max() <= 0.02  # measured 1.3 cm
    assert 1.0 < rec.channel("F_RQ")[rq].max() < 7.0  # measured 2.9 N
    # the stretched antagonist's passive force rises (measured 0.15 N) and the
    # shortened agonist's is 0 at rest again
    f_b = rec.channel("F_RB")[rq]
    assert f_b[0] == 0.0 and 0.05 < f_b.max() < 0.5


def test_equilibrium_under_a_constant_command():
    # static_torque takes the activation held under the command, as the simulation reaches it
    model = BodyModel(muscle=P)
    a = np.zeros(len(HIP.actuators))
    a[HIP.actuators.index("RQ")], a[HIP.actuators.index("LB")] = 3.0, 1.0
    eq = model.equilibrium(a)
    levels = {"RQ": 3.0, "LB": 1.0}
    rec = simulate(model, Schedule.constant(60.0, levels), extra=("kinematics", "actuator"), rtol=1e-9,
                   atol=1e-12)
    final = _states(rec, model)[:, -1]
    np.testing.assert_allclose(final, eq, atol=1e-6)
    assert eq[model.state_names.index("act_RQ")] == pytest.approx(excitation(3.0, P))
    assert eq[0] > 0.1 and eq[2] < -0.02  # RQ flexes the right hip, LB extends the left
