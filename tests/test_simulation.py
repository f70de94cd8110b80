"""The simulator against physics: energy, small-angle frequency, equilibria, convergence."""

import numpy as np
import pytest
from hip_oracle import moment_arm, path_length
from scipy.optimize import brentq

from reflexlite.bodies.hip import HIP, BodyParams, LegParams
from reflexlite.model import BodyModel
from reflexlite.muscles import EccerobotParams, HillParams
from reflexlite.muscles.hill import hill_force
from reflexlite.simulation.schedule import Schedule
from reflexlite.simulation.simulate import simulate

TWITCHES = Schedule.from_segments(
    [(1.0, {}), (0.5, {"RQ": 2.0}), (6.0, {}), (0.5, {"LB": 2.0}), (6.0, {}), (0.5, {"RB": 2.0}), (4.0, {})]
)


def _states(rec, model):
    return np.vstack([rec.channel(n) for n in model.state_names])


def _undamped(k_pe):
    leg = LegParams(damping=0.0)
    return BodyModel(BodyParams(leg, leg), HillParams(k_pe=k_pe), HillParams(k_pe=k_pe))


@pytest.mark.parametrize("k_pe", [0.0, 1.0, 40.0])
def test_passive_undamped_body_conserves_energy(k_pe):
    # Zero activations: only gravity and (if k_pe > 0) the conservative
    # passive springs act. Total energy must stay put over 10 s. The spinning
    # leg swings far enough to drop some springs below their rest length,
    # where the tension-only clamp acts: the spring energy max(l - l0, 0)^2/2
    # stays a potential there.
    model = _undamped(k_pe)
    y0 = np.zeros(model.n_states)
    y0[0], y0[3] = 0.4, -1.5  # right leg displaced, left leg spinning
    rec = simulate(
        model, Schedule.constant(10.0), initial_state=y0, method="DOP853", rtol=1e-12, atol=1e-12,
        extra=("kinematics",), sample_rate=50.0,
    )
    energy = model.mechanical_energy(_states(rec, model))
    assert energy[0] > 0.1
    drift = np.max(np.abs(energy - energy[0])) / energy[0]
    assert drift < 1e-6


def test_energy_is_lost_to_joint_damping():
    model = BodyModel()
    y0 = model.rest_state()
    y0[0] = 0.3
    rec = simulate(model, Schedule.constant(10.0), initial_state=y0, extra=("kinematics",))
    energy = model.mechanical_energy(_states(rec, model))
    assert np.all(np.diff(energy) < 1e-12)
    assert energy[-1] < 0.2 * energy[0]


@pytest.mark.parametrize("mass, length, com", [(1.2, 0.4, 0.2), (3.0, 0.5, 0.25), (0.5, 0.3, 0.1)])
def test_small_angle_frequency_matches_analytic(mass, length, com):
    leg = LegParams(mass=mass, length=length, com_distance=com, damping=0.0)
    body = BodyParams(leg, leg)
    model = BodyModel(body, HillParams(k_pe=0.0), HillParams(k_pe=0.0))
    y0 = np.zeros(model.n_states)
    y0[0] = 1e-3
    rec = simulate(model, Schedule.constant(20.0), initial_state=y0, sample_rate=500.0,
                   method="DOP853", rtol=1e-10, atol=1e-13, extra=("kinematics",))
    q, t = rec.channel("q_R"), rec.time
    # downward zero crossings, located by linear interpolation
    i = np.nonzero((q[:-1] > 0) & (q[1:] <= 0))[0]
    crossings = t[i] + q[i] / (q[i] - q[i + 1]) * (t[i + 1] - t[i])
    measured = 2 * np.pi / np.mean(np.diff(crossings))
    analytic = np.sqrt(mass * 9.81 * com / (mass * length**2 / 3))
    assert len(crossings) >= 10
    assert measured == pytest.approx(analytic, rel=5e-3)
    assert measured == pytest.approx(body.small_angle_frequency("R"), rel=5e-3)


def _static_torque_from_geometry(leg, q, activations, gravity=9.81):
    # built from the public geometry and muscle-law functions, not from the model
    hill = HillParams()
    torque = -gravity * leg.mass * leg.com_distance * np.sin(q)
    for m, a in activations.items():
        origin, insertion = leg.attachments(m)
        rest = hill.rest_fraction * path_length(origin, insertion, 0.0)
        f = hill_force(a, path_length(origin, insertion, q), 0.0, rest, hill)
        torque += f * moment_arm(origin, insertion, q)
    return torque


@pytest.mark.parametrize(
    "levels",
    [{"RQ": 2.0}, {"RB": 1.0, "LQ": 3.0}, {"RQ": 1.0, "RB": 2.5, "LE1": 1.0, "RE2": 0.5}],
)
def test_static_equilibrium_matches_root_finder(levels):
    model = BodyModel()
    rec = simulate(model, Schedule.constant(60.0, levels), extra=("kinematics",), rtol=1e-9, atol=1e-12)
    for side in "RL":
        leg = model.body_params.leg(side)
        acts = {m: levels.get(side + m, 0.0) for m in leg.muscle_names()}
        expected = brentq(lambda q: _static_torque_from_geometry(leg, q, acts), -1.5, 1.5, xtol=1e-14)
        assert rec.channel(f"q_{side}")[-1] == pytest.approx(expected, abs=1e-6)
        assert abs(rec.channel(f"dq_{side}")[-1]) < 1e-6
    # the model's own equilibrium agrees as well
    a = np.array([levels.get(n, 0.0) for n in HIP.actuators])
    np.testing.assert_allclose(model.equilibrium(a)[[0, 2]], rec.sensor[-1, -4:][[0, 2]], atol=1e-6)


@pytest.mark.parametrize("muscle, bound_f, bound_l", [(HillParams(), 5e-5, 2e-7), (EccerobotParams(), 1e-5, 1e-8)])
def test_tightening_rtol_changes_sensors_by_less_than_bound(muscle, bound_f, bound_l):
    # Stated bounds: at the default tolerances, sampled forces are good to
    # 5e-5 N (Hill) / 1e-5 N (ECCEROBOT) and lengths to 2e-7 / 1e-8 m
    # (measured: 8e-6 N, 2e-8 m; 5e-7 N, 2e-10 m).
    model = BodyModel(muscle=muscle)
    coarse = simulate(model, TWITCHES)
    fine = simulate(model, TWITCHES, rtol=coarse.metadata["solver"]["rtol"] / 1000, atol=1e-12)
    nf = len(HIP.motor_names)
    diff = np.abs(coarse.sensor - fine.sensor)
    assert diff[:, :nf].max() < bound_f
    assert diff[:, nf:].max() < bound_l
    # and it is not trivially zero: the two runs are distinct computations
    assert diff.max() > 0


def test_sampling_grid_and_channel_layout():
    rec = simulate(BodyModel(), TWITCHES)
    assert rec.motor_names == HIP.motor_names
    assert rec.sensor_names == HIP.sensor_names
    assert rec.time[0] == 0.0 and rec.time[-1] == pytest.approx(TWITCHES.duration)
    np.testing.assert_allclose(np.diff(rec.time), 0.05)
    # motor columns are the schedule sampled on the grid (right-continuous)
    np.testing.assert_array_equal(rec.motor, TWITCHES.level_at(rec.time)[:, :4])


def test_hill_force_is_read_before_the_command_takes_effect():
    rec = simulate(BodyModel(), TWITCHES)
    k = int(np.argmax(rec.channel("M_RQ") > 0))  # the twitch starts at sample k
    assert rec.time[k] == pytest.approx(1.0)
    f = rec.channel("F_RQ")
    assert f[k] < 0.1 < 1.0 < f[k + 1]


def test_switch_times_off_the_sample_grid():
    sched = Schedule.from_segments([(0.525, {}), (0.3333, {"RB": 2.0}), (2.0, {})])
    rec = simulate(BodyModel(), sched)
    on = rec.channel("M_RB") > 0
    np.testing.assert_array_equal(np.nonzero(on)[0], np.arange(11, 18))  # 0.55 .. 0.85 s
    # equivalent to integrating one long solve with the same switches: compare
    # with a finer-tolerance run as the reference
    fine = simulate(BodyModel(), sched, rtol=1e-10, atol=1e-12)
    np.testing.assert_allclose(rec.sensor, fine.sensor, atol=1e-4)


def test_breaks_rounded_next_to_a_sample_keep_their_own_level():
    # 0.1 + 0.05 = 0.15000000000000002 in floating point: the break sits just
    # above the sample at 0.15 and is snapped onto it
    sched = Schedule.from_segments([(0.1, {}), (0.05, {"RQ": 2.0}), (0.7, {"RQ": 5.0}), (1.0, {})])
    assert sched.breaks[2] != 0.15
    rec = simulate(BodyModel(), sched)
    np.testing.assert_array_equal(rec.channel("M_RQ")[:18], [0, 0, 2] + [5] * 14 + [0])
    # the same as with the breaks written exactly
    exact = Schedule(np.array([0.0, 0.1, 0.15, 0.85, 1.85]), sched.levels)
    np.testing.assert_allclose(rec.sensor, simulate(BodyModel(), exact).sensor, atol=1e-6)


def test_a_twitch_has_the_thesis_magnitudes():
    rec = simulate(BodyModel(), TWITCHES)
    rq = rec.time < 7.0  # the right Quadriceps twitch and its settling
    dl_q = rec.channel("L_RQ")[rq] - rec.channel("L_RQ")[0]
    dl_b = rec.channel("L_RB")[rq] - rec.channel("L_RB")[0]
    assert 0.01 <= -dl_q.min() <= 0.02  # agonist shortens by 1-2 cm
    assert 0.005 <= dl_b.max() <= 0.02  # antagonist lengthens
    assert 1.0 < rec.channel("F_RQ")[rq].max() < 7.0  # a few N
    # the Hill antagonist's force hardly changes: only its passive spring
    assert np.ptp(rec.channel("F_RB")[rq]) < 0.05


def test_hill_muscles_never_go_slack():
    rec = simulate(BodyModel(), TWITCHES, extra=("external",))
    for m in HIP.actuators:
        assert rec.channel(f"F_{m}").min() > 0


def test_eccerobot_goes_slack_when_driven_backwards():
    sched = Schedule.from_segments([(0.5, {}), (1.0, {"RQ": -2.0}), (1.0, {})])
    rec = simulate(BodyModel(muscle=EccerobotParams()), sched, extra=("actuator",))
    f = rec.channel("F_RQ")
    assert f[0] == pytest.approx(0.5, abs=0.01)  # pretension
    assert np.any(f == 0.0)
    assert rec.channel("phi_RQ")[-1] < 0  # unwound
    assert np.all(np.isfinite(rec.channel("L_RQ")))


def test_eccerobot_holds_its_position_under_an_external_pull():
    # Zero command on every motor, a strong external pull stretching the right
    # Quadriceps for 5 s: the motor angle must stay within 2e-3 rad (10 um of line).
    sched = Schedule.from_segments([(0.5, {}), (5.0, {"RE2": 5.0}), (1.0, {})])
    held = simulate(BodyModel(muscle=EccerobotParams()), sched, extra=("actuator",))
    free = simulate(BodyModel(muscle=EccerobotParams(driven_efficiency=0.09618)), sched, extra=("actuator",))
    assert held.channel("F_RQ").max() > 3.0  # the pull really loads the cord
    assert np.abs(held.channel("phi_RQ")).max() < 2e-3
    # a back-drivable gearbox pays out far more line under the same pull
    assert np.abs(free.channel("phi_RQ")).max() > 100 * np.abs(held.channel("phi_RQ")).max()


@pytest.mark.parametrize("muscle", ["hill", "eccerobot"])
def test_contracting_one_muscle_loads_the_antagonist_only_for_eccerobot(muscle):
    params = HillParams() if muscle == "hill" else EccerobotParams()
    sched = Schedule.from_segments([(1.0, {}), (0.5, {"RQ": 2.0}), (0.5, {})])
    rec = simulate(BodyModel(muscle=params), sched)
    rise = rec.channel("F_RB")[rec.time <= 2.0].max() - rec.channel("F_RB")[0]
    if muscle == "eccerobot":
        assert rise > 1.0
    else:
        assert rise < 0.05


def test_closed_loop_controller_matches_open_loop():
    calls = []

    def controller(t, sensors):
        calls.append((t, sensors.shape))
        return [2.0 if 1.0 <= t < 1.5 else 0.0, 0.0, 0.0, 0.0]

    sched = Schedule.constant(3.0)
    closed = simulate(BodyModel(), sched, controller=controller)
    opened = simulate(BodyModel(), Schedule.from_segments([(1.0, {}), (0.5, {"RQ": 2.0}), (1.5, {})]))
    np.testing.assert_array_equal(closed.motor, opened.motor)
    np.testing.assert_allclose(closed.sensor, opened.sensor, atol=1e-5)
    assert closed.metadata["closed_loop"] is True
    assert len(calls) == len(closed.time) - 1 and calls[0] == (0.0, (8,))


def test_closed_loop_does_not_restart_a_quiet_limb(monkeypatch):
    # the right leg's command changes at every sample, the left leg's never: limb by limb,
    # the left leg is integrated ahead in a few runs instead of once per segment, and the
    # result is the joint integration's within the solver's tolerance
    from reflexlite.simulation.integrators import METHODS

    calls = []
    integrate = METHODS["odeint"]

    def counting(f, a, b, y, t_eval, rtol, atol):
        calls.append((a, b))
        return integrate(f, a, b, y, t_eval, rtol, atol)

    def controller(t, sensors):
        return [0.5 + 0.5 * (round(20 * t) % 2), 0.0, 0.0, 0.0]

    monkeypatch.setitem(METHODS, "odeint", counting)
    sched = Schedule.constant(2.0)
    separate = simulate(BodyModel(), sched, controller=controller)
    n_segments = len(separate.time) - 1  # the right leg: one per sample interval
    assert n_segments <= len(calls) < n_segments + 10
    joint = simulate(BodyModel(), sched, controller=controller, limbs="joint")
    np.testing.assert_array_equal(separate.motor, joint.motor)
    np.testing.assert_allclose(separate.sensor, joint.sensor, atol=1e-5)


@pytest.mark.parametrize("muscle", ["hill", "eccerobot"])
def test_a_reused_derivative_buffer_changes_no_bit(muscle, monkeypatch):
    # odeint copies f's result at once, so a limb without muscle states may hand back one
    # buffer (faster); the samples are the bits of a new list per call
    from reflexlite.simulation.integrators import METHODS

    model = BodyModel(muscle=HillParams() if muscle == "hill" else EccerobotParams())
    a = np.array([1.0, 0.0, 0.0, 0.5, 0.0, 0.0, 0.0, 0.0])
    y = model.rest_state()[model.limb_states[0]] + 0.01
    reused, fresh = model.limb_rhs(0, a, reuse=True), model.limb_rhs(0, a)
    first = reused(0.0, y)
    np.testing.assert_array_equal(first, fresh(0.0, y))
    assert (reused(0.0, y + 0.1) is first) == (muscle == "hill")  # ECCEROBOT has spool states: lists
    sched = Schedule.from_segments([(0.5, {}), (0.5, {"RQ": 1.5, "LE2": 1.0}), (1.0, {})])
    rec = simulate(model, sched)
    monkeypatch.setattr(METHODS["odeint"], "copies_result", False)
    np.testing.assert_array_equal(rec.sensor, simulate(model, sched).sensor)


def test_absolute_tolerance_per_state():
    # a mapping from state-name prefix (the longest match counts) or one value per state
    model = BodyModel(muscle=EccerobotParams())
    sched = Schedule.from_segments([(0.5, {}), (0.5, {"RQ": 2.0}), (0.5, {})])
    rec = simulate(model, sched)  # the ECCEROBOT default: 1e-6 rad/s on the spool speeds
    want = [1e-6 if n.startswith("w_") else 1e-9 for n in model.state_names]
    assert rec.metadata["solver"]["atol"] == dict(zip(model.state_names, want))
    for same in (np.array(want), rec.metadata["solver"]["atol"]):  # one per state, or as recorded
        np.testing.assert_array_equal(rec.sensor, simulate(model, sched, atol=same).sensor)
    assert simulate(model, sched, atol=np.array(1e-9)).metadata["solver"]["atol"] == 1e-9
    uniform = simulate(model, sched, atol={"": 1e-9, "q": 1e-9})
    assert uniform.metadata["solver"]["atol"] == 1e-9
    np.testing.assert_array_equal(uniform.sensor, simulate(model, sched, atol=1e-9).sensor)
    for bad, match in [({"w_": 1e-6}, "no tolerance for the state 'q_R'"), ({"": 0.0}, r"atol\[''\]"),
                       ({"": 1e-9, "W_": 1e-6}, "prefix 'W_' matches no state"),
                       (np.full(3, 1e-9), "one tolerance per state"), ({"": float("nan")}, "atol"),
                       (np.r_[-1.0, np.full(11, 1e-9)], "state 'q_R'")]:
        with pytest.raises(ValueError, match=match):
            simulate(model, sched, atol=bad)


def test_controller_sees_the_sensors_just_read():
    seen = []

    def controller(t, sensors):
        seen.append(sensors.copy())
        return np.zeros(4)

    rec = simulate(BodyModel(), Schedule.constant(1.0, {"RE2": 3.0}), controller=controller)
    np.testing.assert_array_equal(np.array(seen), rec.sensor[:-1])


def test_simulation_is_deterministic():
    a = simulate(BodyModel(muscle=EccerobotParams()), TWITCHES)
    b = simulate(BodyModel(muscle=EccerobotParams()), TWITCHES)
    np.testing.assert_array_equal(a.sensor, b.sensor)


# -- bad input ------------------------------------------------------------------------


def test_schedule_rejects_bad_input():
    with pytest.raises(ValueError, match="duration"):
        Schedule.from_segments([(-1.0, {})])
    with pytest.raises(ValueError, match="duration"):
        Schedule.from_segments([(float("nan"), {})])
    with pytest.raises(ValueError, match="unknown muscle 'RX'"):
        Schedule.from_segments([(1.0, {"RX": 1.0})])
    with pytest.raises(ValueError, match="level of RQ"):
        Schedule.from_segments([(1.0, {"RQ": float("nan")})])
    with pytest.raises(ValueError, match=r"levels must have shape \(1, 8\)"):
        Schedule([0.0, 1.0], np.zeros((1, 4)))
    with pytest.raises(ValueError, match="strictly increasing"):
        Schedule([0.0, 1.0, 1.0], np.zeros((2, 8)))
    with pytest.raises(ValueError, match="start at 0"):
        Schedule([0.5, 1.0], np.zeros((1, 8)))


def test_simulate_rejects_bad_input():
    model, sched = BodyModel(), Schedule.constant(1.0)
    with pytest.raises(ValueError, match="method"):
        simulate(model, sched, method="Euler")
    with pytest.raises(ValueError, match="rtol"):
        simulate(model, sched, rtol=-1e-6)
    with pytest.raises(ValueError, match="sample_rate"):
        simulate(model, sched, sample_rate=0)
    with pytest.raises(ValueError, match="initial_state"):
        simulate(model, sched, initial_state=np.zeros(3))
    with pytest.raises(ValueError, match="initial_state"):
        simulate(model, sched, initial_state=[np.nan, 0, 0, 0])
    with pytest.raises(ValueError, match="extra"):
        simulate(model, sched, extra=("joint_torques",))
    with pytest.raises(ValueError, match="controller must return 4"):
        simulate(model, sched, controller=lambda t, s: [1.0, 2.0])
    with pytest.raises(ValueError, match="schedule"):
        simulate(model, {"RQ": 2.0})
    with pytest.raises(ValueError, match="activation must have shape"):
        model.rhs(np.zeros(4))
    with pytest.raises(ValueError, match="muscle"):
        BodyModel(muscle="hill")


def test_closed_loop_schedule_ending_off_the_sample_grid():
    # the last sample (2.0 s) comes before the end (2.023 s): the controller is called there
    # too, and the run finishes; agreement with a tight solve_ivp run
    model = BodyModel()
    schedule = Schedule.from_segments([(0.513, {}), (1.0, {"RE2": 2.0}), (0.51, {})])
    calls = []

    def controller(t, sensors):
        calls.append(t)
        return [0.0, 0.0, 0.0, 0.0] if sensors[4] < 0.351 else [0.5, 0.0, 0.0, 0.0]

    rec = simulate(model, schedule, controller=controller)
    assert rec.time[-1] == 2.0 and calls == list(rec.time)
    calls.clear()
    ref = simulate(model, schedule, controller=controller, method="DOP853", rtol=1e-10, atol=1e-12)
    np.testing.assert_array_equal(rec.motor, ref.motor)
    assert np.abs(rec.sensor - ref.sensor).max() < 1e-6
