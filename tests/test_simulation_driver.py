"""Adversarial tests of the closed-loop driver, the per-state atol and the reused derivative buffer.

Random schedules (breaks on and off the 20 Hz grid, within rounding of it,
very short segments, externals of one or both legs switching, ending on or
off the grid) and controllers that are pure functions of the sample index
(changing every sample, with a period, on one leg only, holding forever,
changing by 1e-12): every path must then give the same motor column, call
the controller once at every sample in order, report rising progress that
ends at the duration, and agree with a tight reference within the solver's
tolerance.
"""

import numpy as np
import pytest
from hypothesis import HealthCheck, Phase, example, given, settings
from hypothesis import strategies as st

from reflexlite import load_recording
from reflexlite.bodies import leg_body
from reflexlite.model import BodyModel
from reflexlite.muscles import EccerobotParams
from reflexlite.simulation.integrators import METHODS
from reflexlite.simulation.schedule import Schedule
from reflexlite.simulation.simulate import DEFAULTS, simulate

# no shrinking: a failing example is printed as drawn (a shrink takes minutes here)
FAST = (Phase.explicit, Phase.reuse, Phase.generate)
KINDS = ("every", "period3", "period5", "period7", "one_leg", "hold", "tiny", "drift")


def random_schedule(rng, model, total):
    """Segments of random kinds on the model's externals, about ``total`` s long."""
    segments, t = [], 0.0
    while t < total:
        kind = rng.integers(4)
        if kind == 0:
            d = 0.05 * rng.integers(1, 8)  # on the grid
        elif kind == 1:
            d = rng.uniform(0.001, 0.3)  # off the grid
        elif kind == 2:
            d = rng.uniform(1e-5, 1e-3)  # very short
        else:
            d = 0.05 * rng.integers(1, 4) + 1e-10 * rng.choice([-1, 1])  # within rounding of the grid
        side = rng.integers(3)  # right, left or both legs' externals
        levels = {e: float(rng.choice([0.0, 1.0, 2.0])) for e in model.names.external
                  if (side == 2 or e.startswith("RL"[side])) and rng.random() < 0.5}
        segments.append((d, levels))
        t += d
    if rng.random() < 0.5:  # end on the grid (the sum of floats: maybe 1 ulp off it)
        segments.append((0.05 * np.ceil(t / 0.05 + 1e-9) - t + 0.05, {}))
    return Schedule.from_segments(segments, actuators=model.names.actuators)


def index_controller(kind, n_legs, seed, rate=20.0):
    """A controller that depends on the sample index only, so every path must give the same motors."""
    table = np.random.default_rng(seed).choice([0.0, 0.5, 1.0, 1.5], size=(2000, n_legs))

    def controller(t, sensors):
        k = int(round(t * rate))
        if kind == "every":
            return table[k]
        if kind.startswith("period"):
            return table[k // int(kind[6:])]
        if kind == "one_leg":
            return np.where(np.arange(n_legs) < n_legs // 2, table[k], 0.0)
        if kind == "hold":
            return table[0]
        if kind == "tiny":
            return table[0] + 1e-12 * (k % 2)
        return table[int(np.sqrt(3 * k))]  # "drift": holds that grow

    return controller


def run(model, schedule, controller, **kw):
    calls, reports = [], []

    def wrapped(t, sensors):
        assert sensors.shape == (len(model.names.sensor_names),)
        calls.append(t)
        return controller(t, sensors)

    rec = simulate(model, schedule, controller=wrapped, progress=lambda t, d: reports.append((t, d)), **kw)
    # the controller: once at every sample, in order (but at a last sample on the end)
    expected = rec.time if rec.time[-1] < schedule.duration * (1 - 1e-9) else rec.time[:-1]
    assert calls == list(expected)
    assert np.all(np.isfinite(rec.motor)) and np.all(np.isfinite(rec.sensor))
    times = [t for t, _ in reports]
    assert all(b >= a for a, b in zip(times, times[1:])), "progress falls"
    assert reports[-1] == (schedule.duration, schedule.duration), f"progress ends at {reports[-1]}"
    return rec


def largest(a, b, n_legs, first=0):
    a, b = a.sensor[first:], b.sensor[first:]
    return np.abs(a[:, :n_legs] - b[:, :n_legs]).max(), np.abs(a[:, n_legs:2 * n_legs] - b[:, n_legs:2 * n_legs]).max()


#: Global-error factor of the path bounds (``solver_bounds``). LSODA holds each step's local error
#: under rtol |y| + atol; over a run the errors of all its steps and restarts add up, and a stiff
#: force-velocity law magnifies a speed error in the force. For these damped bodies the total is a
#: modest multiple of the local tolerance: a scan of 120 drawn hip examples and 40 leg examples
#: (the strategies below, benchmarks-style, outside the test) found path differences of at most
#: 124 rtol max|F| in the forces and 6 rtol max|L| in the lengths. 2000 leaves a wide margin and
#: still sits three orders of magnitude under what a wrong path gives (a command one sample off
#: moves a twitch's force by about 1 N and its length by about 1 mm).
GLOBAL_ERROR_FACTOR = 2000.0


def solver_bounds(reference, n_legs, rtol):
    """Largest admissible force and length differences: ``K rtol`` times each kind's largest value."""
    forces, lengths = reference.sensor[:, :n_legs], reference.sensor[:, n_legs:2 * n_legs]
    return (GLOBAL_ERROR_FACTOR * rtol * np.abs(forces).max(),
            GLOBAL_ERROR_FACTOR * rtol * np.abs(lengths).max())


def check_paths(model, schedule, controller, bounds=None, reference=True, **tolerances):
    """Every closed-loop path (separate, joint, an rtol 1e-10 reference, the open-loop replay) agrees.

    ``bounds`` are fixed ``(force, length)`` limits; by default they follow from the solver's rtol
    (``solver_bounds``), so a test at a tighter rtol asks for proportionally closer agreement.
    """
    n = len(model.names.leg)
    separate = run(model, schedule, controller, **tolerances)
    joint = run(model, schedule, controller, limbs="joint", **tolerances)
    if bounds is None:
        rtol = tolerances.get("rtol", DEFAULTS[model.muscle_name]["rtol"])
        bounds = solver_bounds(separate, n, rtol)
    force_tol, length_tol = bounds
    np.testing.assert_array_equal(separate.motor, joint.motor)
    force, length = largest(separate, joint, n)
    assert force < force_tol and length < length_tol, (force, length, bounds)
    if reference:
        ref = run(model, schedule, controller, method="DOP853", rtol=1e-10, atol=1e-12)
        np.testing.assert_array_equal(separate.motor, ref.motor)
        for rec in (separate, joint):
            force, length = largest(rec, ref, n)
            assert force < force_tol and length < length_tol, (force, length, bounds)
    # the same commands as an open-loop schedule: the other driver loop, the same solution
    levels = schedule.levels.copy()
    breaks = np.union1d(schedule.breaks, separate.time[separate.time < schedule.duration])
    mid = 0.5 * (breaks[:-1] + breaks[1:])
    levels = np.array([schedule.level_at(t) for t in mid])
    levels[:, :n] = separate.motor[np.searchsorted(separate.time, mid, side="right") - 1]
    opened = simulate(model, Schedule(breaks, levels, actuators=schedule.actuators), **tolerances)
    np.testing.assert_array_equal(opened.motor, separate.motor)
    # (sample 0: the open loop reads it with the first command, the closed loop before any)
    force, length = largest(separate, opened, n, first=1)
    assert force < force_tol and length < length_tol, (force, length, bounds)


@pytest.mark.slow
@settings(max_examples=12, deadline=None, suppress_health_check=[HealthCheck.too_slow],
          phases=FAST)
@given(seed=st.integers(0, 2**31 - 1), kind=st.sampled_from(KINDS), total=st.floats(0.2, 1.5))
@example(seed=33683974, kind="period5", total=1.1)  # 2.2e-7 m: broke the old fixed 2e-7 m bound
def test_hill_hip_closed_loop_paths_agree(seed, kind, total):
    model = BodyModel()
    schedule = random_schedule(np.random.default_rng(seed), model, total)
    check_paths(model, schedule, index_controller(kind, 4, seed))


@pytest.mark.slow
@settings(max_examples=6, deadline=None, suppress_health_check=[HealthCheck.too_slow],
          phases=FAST)
@given(seed=st.integers(0, 2**31 - 1), kind=st.sampled_from(KINDS), total=st.floats(0.2, 1.0))
def test_leg_body_closed_loop_paths_agree(seed, kind, total):
    # at rtol 1e-9, so that the paths are compared well inside the rtol 1e-10 reference's accuracy
    # as well as each other's
    model = BodyModel(leg_body())
    schedule = random_schedule(np.random.default_rng(seed), model, total)
    check_paths(model, schedule, index_controller(kind, 12, seed), rtol=1e-9, atol=1e-10)


@pytest.mark.parametrize("kind", ["every", "hold"])
def test_eccerobot_hip_closed_loop_paths_agree(kind):
    # One fixed example (no search), so fixed bounds, tighter than solver_bounds would give: the
    # stiff drive train at its default tolerances (1e-6 rad/s on the spool speeds) measured
    # 1.1e-4 N and 3e-9 m here; a wrong path is off by newtons and millimetres.
    model = BodyModel(muscle=EccerobotParams())
    schedule = random_schedule(np.random.default_rng(7), model, 0.5)
    check_paths(model, schedule, index_controller(kind, 4, 3), bounds=(2e-4, 1e-8), reference=False)


@pytest.mark.parametrize("durations, grid", [((0.1, 0.2, 0.4), 0.7), ((0.7, 0.1, 0.1), 0.9)])
def test_progress_ends_at_a_duration_one_ulp_off_the_grid(durations, grid):
    # 0.1 + 0.2 + 0.4 = 0.7000000000000001, 0.7 + 0.1 + 0.1 = 0.8999999999999999: the last
    # sample is snapped onto the end; the last report must still be the duration
    schedule = Schedule.from_segments([(durations[0], {}), (durations[1], {"RE1": 1.0}), (durations[2], {})])
    assert schedule.duration != grid and abs(schedule.duration - grid) < 1e-15
    for limbs in ("joint", "separate"):
        for controller in (None, lambda t, s: [0.0, 0.5, 0.0, 0.0]):
            reports = []
            simulate(BodyModel(), schedule, controller=controller, limbs=limbs,
                     progress=lambda t, d: reports.append((t, d)))
            assert reports[-1] == (schedule.duration, schedule.duration), (limbs, controller, reports[-1])


# -- the reused derivative buffer -----------------------------------------------------


@pytest.mark.parametrize("method", sorted(METHODS))
def test_only_an_integrator_that_copies_gets_a_reused_buffer(method, monkeypatch):
    model = BodyModel()
    asked = []
    limb_rhs = BodyModel.limb_rhs

    def spy(self, limb, activation, *, reuse=False):
        asked.append(reuse)
        return limb_rhs(self, limb, activation, reuse=reuse)

    monkeypatch.setattr(BodyModel, "limb_rhs", spy)
    schedule = Schedule.from_segments([(0.2, {}), (0.2, {"RE1": 1.0})])
    simulate(model, schedule, method=method, limbs="separate")
    simulate(model, schedule, method=method, limbs="separate", controller=lambda t, s: [0.0, 0.0, t, 0.0])
    assert asked and set(asked) == {method == "odeint"}


@pytest.mark.parametrize("body", ["hip", "leg"])
def test_reused_buffer_changes_no_bit_in_closed_loop(body, monkeypatch):
    model = BodyModel() if body == "hip" else BodyModel(leg_body())
    n = len(model.names.leg)
    schedule = random_schedule(np.random.default_rng(11), model, 1.0)
    controller = index_controller("period3", n, 5)
    reused = simulate(model, schedule, controller=controller)
    monkeypatch.setattr(METHODS["odeint"], "copies_result", False)
    fresh = simulate(model, schedule, controller=controller)
    np.testing.assert_array_equal(reused.motor, fresh.motor)
    np.testing.assert_array_equal(reused.sensor, fresh.sensor)


@settings(max_examples=30, deadline=None)
@given(st.lists(st.floats(-1.0, 1.0), min_size=4, max_size=4), st.integers(0, 1),
       st.lists(st.floats(0.0, 2.0), min_size=8, max_size=8))
def test_reused_buffer_holds_the_fresh_derivative(y, limb, activation):
    model = BodyModel()
    f, g = model.limb_rhs(limb, activation, reuse=True), model.limb_rhs(limb, activation)
    first = f(0.0, np.array(y)).copy()
    np.testing.assert_array_equal(first, g(0.0, np.array(y)))
    np.testing.assert_array_equal(f(0.0, np.array(y) + 0.1), g(0.0, np.array(y) + 0.1))


# -- atol ---------------------------------------------------------------------------------


def test_per_state_atol_survives_npz_and_is_documented_absent_from_csv(tmp_path):
    model = BodyModel(muscle=EccerobotParams())
    schedule = Schedule.from_segments([(0.2, {}), (0.2, {"RQ": 2.0})])
    rec = simulate(model, schedule, controller=lambda t, s: [0.0, 0.0, 1.0 * (t > 0.1), 0.0])
    atol = rec.metadata["solver"]["atol"]
    assert atol == {n: 1e-6 if n.startswith("w_") else 1e-9 for n in model.state_names}
    rec.save(tmp_path / "r.npz")
    assert load_recording(tmp_path / "r.npz").metadata["solver"]["atol"] == atol
    rec.save(tmp_path / "r.csv")  # CSV keeps no metadata (load_recording's docstring)
    np.testing.assert_array_equal(load_recording(tmp_path / "r.csv").sensor, rec.sensor)
    # the recorded tolerances reproduce the recording
    again = simulate(model, schedule, atol=atol, controller=lambda t, s: [0.0, 0.0, 1.0 * (t > 0.1), 0.0])
    np.testing.assert_array_equal(again.sensor, rec.sensor)


@pytest.mark.parametrize("bad, match", [
    ("1e-9", "atol must be a real number"), (True, "atol"), ([1e-9], "one tolerance per state"),
    ({}, "no tolerance for the state 'q_R'"), ({"": np.array([1e-9])}, r"atol\[''\]"),
    ({"": 1e-9, 3: 1.0}, "got 3"), (np.full((2, 6), 1e-9), "1-dimensional"), (np.inf, "finite"),
    ({"": np.inf}, r"atol\[''\] must be finite"), ({"": None}, r"atol\[''\]"), (0, "positive"),
    (np.full(12, np.nan), "non-finite"), (np.r_[np.full(11, 1e-9), 0.0], "state 'w_LB'"),
    ({"": True}, r"atol\[''\]"),
])
def test_bad_atol_names_the_value(bad, match):
    with pytest.raises(ValueError, match=match):
        simulate(BodyModel(muscle=EccerobotParams()), Schedule.constant(0.1), atol=bad)


@pytest.mark.parametrize("closed", [False, True])
@pytest.mark.parametrize("limbs", ["joint", "separate"])
def test_each_limb_gets_its_own_states_absolute_tolerances(limbs, closed, monkeypatch):
    # one distinct tolerance per state: the integrator must see exactly the entries of the
    # states it integrates (the whole vector jointly, each limb's own entries separately)
    model = BodyModel(muscle=EccerobotParams())
    atol = 1e-9 * (1.0 + np.arange(model.n_states))
    seen = []
    integrate = METHODS["odeint"]

    def spy(f, a, b, y, t_eval, rtol, tol):
        seen.append(tuple(np.atleast_1d(tol)))
        assert np.shape(tol) == np.shape(y)
        return integrate(f, a, b, y, t_eval, rtol, tol)

    spy.copies_result = True
    monkeypatch.setitem(METHODS, "odeint", spy)
    controller = (lambda t, s: [0.0, 0.0, 1.0 * (t > 0.1), 0.0]) if closed else None
    simulate(model, Schedule.from_segments([(0.2, {}), (0.1, {"RQ": 1.0})]), atol=atol, limbs=limbs,
             controller=controller)
    want = {tuple(atol)} if limbs == "joint" else {tuple(atol[list(i)]) for i in model.limb_states}
    assert set(seen) == want


def test_reused_buffer_takes_a_list_as_the_fresh_one_does():
    # limb_rhs: ``y`` is an ndarray or a list, with or without reuse
    model = BodyModel()
    f, g = model.limb_rhs(0, np.zeros(8), reuse=True), model.limb_rhs(0, np.zeros(8))
    np.testing.assert_array_equal(f(0.0, [0.1, 0.0]), g(0.0, [0.1, 0.0]))
    np.testing.assert_array_equal(f(0.0, (0.2, 0.1)), g(0.0, np.array([0.2, 0.1])))
