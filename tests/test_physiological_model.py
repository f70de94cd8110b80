"""The physiological muscle in the model: the extension point, and the core's physics tests with it.

Energy with zero activation on an undamped body, convergence as rtol
tightens, the activation time constants seen in the simulated force, the
twitch magnitudes of the thesis, equilibria under constant commands.
"""

import math

import numpy as np
import pytest

from reflexlite import BodyModel, simulate
from reflexlite.bodies.hip import HIP, BodyParams, LegParams
from reflexlite.muscles import MUSCLE_MODELS, PhysiologicalParams, muscle_params
from reflexlite.muscles.physiological import muscle_kernel
from reflexlite.muscles.physiological_law import (
    activation_rate,
    excitation,
    muscle_force,
    passive_energy,
    passive_force_length,
)
from reflexlite.simulation.schedule import Schedule

P = PhysiologicalParams()
TWITCHES = Schedule.from_segments(
    [(1.0, {}), (0.5, {"RQ": 2.0}), (6.0, {}), (0.5, {"LB": 2.0}), (6.0, {}), (0.5, {"RB": 2.0}), (4.0, {})]
)


def _states(rec, model):
    return np.vstack([rec.channel(n) for n in model.state_names])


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
