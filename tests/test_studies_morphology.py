"""A change of morphology part-way through a run: the learner follows the new body."""

import numpy as np
import pytest

from reflexlite.bodies import PELVIS, MusclePath, PlanarBody, leg_body, leg_limb
from reflexlite.bodies.leg import LEG_PATHS
from reflexlite.model import BodyModel
from reflexlite.muscles import HillParams
from reflexlite.protocol import cycled_schedule, twitch_order
from reflexlite.simulation.schedule import Schedule
from reflexlite.studies.morphology import join_runs, morphology_change, settled_after, window_start

#: The rectus femoris's origin moved from in front of the hip to behind it: a hip extensor now.
RF_BEHIND = dict(LEG_PATHS, RF=MusclePath(((PELVIS, (-0.05, 0.05)), ("thigh", (0.05, 0.38)),
                                           ("shank", (0.045, 0.07)))))


def one_leg(**kw):
    return BodyModel(PlanarBody((("R", leg_limb(**kw)),)), HillParams())


def test_twitch_order_cycles_through_every_muscle():
    order = twitch_order("ABC", 3, np.random.default_rng(1))
    assert [sorted(order[k:k + 3]) for k in (0, 3, 6)] == [["A", "B", "C"]] * 3
    assert order == twitch_order("ABC", 3, np.random.default_rng(1))
    with pytest.raises(ValueError, match="rng"):
        twitch_order("AB", 1, 3)


def test_cycled_schedule_twitches_each_muscle_once_per_cycle():
    model = BodyModel(leg_body(), HillParams())
    plan = cycled_schedule(model.names, 2, seed=4)
    schedule, rest_until, order = plan.schedule, plan.rest_until, [m for _, m in plan.twitches]
    assert rest_until == 20.0 and sorted(order) == sorted(model.names.leg * 2)
    assert schedule.duration == pytest.approx(40.0 + 24 * 20.5)
    onsets = [t for t in np.arange(40.0, schedule.duration, 20.5)]
    levels = schedule.level_at(np.array(onsets) + 0.25)
    assert [model.names.actuators[int(np.argmax(row))] for row in levels] == order
    assert np.all(schedule.level_at(np.array(onsets) + 1.0) == 0)


def test_window_start_holds_the_last_twitches_of_every_muscle():
    assert window_start(list("ABCAB"), 1) == 2  # C's last twitch is the earliest needed
    assert window_start(list("ABCAB"), 2) == 0
    assert window_start(list("AAAB"), 1) == 2


def test_settled_after():
    assert settled_after([3, 1, 0, 2, 0, 0]) == 5  # matches for good after the fifth twitch
    assert settled_after([0, 0]) == 1
    assert settled_after([0, 1]) is None


def test_joined_runs_continue_the_state_and_equal_one_run_without_a_change():
    model = one_leg()
    first = cycled_schedule(model.names, 1, seed=0).schedule
    second = Schedule.constant(10.0, {"RHF": 0.0}, model.names.actuators).then(
        Schedule.constant(0.5, {"RKE": 2.0}, model.names.actuators)).then(
        Schedule.constant(9.5, {}, model.names.actuators))
    from reflexlite.simulation.simulate import simulate

    joined = join_runs(model, model, first, second)
    whole = simulate(model, first.then(second))
    np.testing.assert_array_equal(joined.time, whole.time)
    # the same body on both sides of the join: the solver restarts there, nothing else differs
    np.testing.assert_allclose(joined.sensor, whole.sensor, rtol=1e-5, atol=1e-7)
    with pytest.raises(ValueError, match="state layout"):
        join_runs(model, BodyModel(leg_body(), HillParams()), first, second)
    with pytest.raises(ValueError, match="whole number of samples"):
        join_runs(model, model, first, Schedule.constant(1.01, {}, model.names.actuators))


@pytest.mark.slow
def test_the_learner_follows_a_moved_attachment():
    before, after = one_leg(), one_leg(paths=RF_BEHIND)
    r = morphology_change(before, after, cycles_before=2, cycles_after=3, seed=0)
    assert r.entries_changed == 4  # RF's pairings with the one-joint hip muscles
    for rule in ("thesis", "hebbian"):
        bad, old = r.disagreements[rule], r.old_disagreements[rule]
        assert bad[0] > 0  # right after the change the table is the old body's
        assert r.twitches_to_match[rule] is not None and bad[-1] == 0
        assert old[-1] >= r.entries_changed - 1  # and then it is no longer the old body's
    # the thesis rule over a one-twitch-per-muscle window forgets the old body within a cycle
    assert r.twitches_to_match["thesis"] <= 6
    # the online rule forgets gradually: it needs longer
    assert r.twitches_to_match["hebbian"] > r.twitches_to_match["thesis"]


def test_a_change_that_does_not_change_the_prediction_keeps_the_table():
    import dataclasses

    from reflexlite.bodies.leg import SHANK

    heavy = dataclasses.replace(SHANK, mass=2 * SHANK.mass, inertia=2 * SHANK.inertia)
    r = morphology_change(one_leg(), one_leg(shank=heavy), cycles_before=2, cycles_after=1, seed=1)
    assert r.entries_changed == 0
    assert np.all(r.disagreements["thesis"] == 0) and r.twitches_to_match["thesis"] == 1


@pytest.mark.parametrize(("kwargs", "match"), [
    ({"before": "leg"}, "before must be a BodyModel"),
    ({"window": 0}, "window"),
    ({"cycles_after": 0}, "cycles_after"),
    ({"params": {"n_smt": 3}}, "params must be a ProtocolParams"),
    ({"settle_after": -1.0}, "settle_after"),
])
def test_bad_arguments_are_named(kwargs, match):
    model = one_leg()
    kwargs = {"before": model, "after": model, **kwargs}
    with pytest.raises(ValueError, match=match):
        morphology_change(kwargs.pop("before"), kwargs.pop("after"), **kwargs)
