"""The thesis's claim as a property: on random legs, the learned length signs are the predicted ones.

Each example is one random leg of ``tests/test_expected_prediction.py`` (segment
lengths, masses and centres of mass, joint damping and knee spring,
attachment and via points, a random subset of at least two of the six
muscles: any mix of one- and two-joint muscles), its hip damping drawn from
0.15-0.4 N m s/rad so the leg is still before the next twitch (the note on
damping in :mod:`reflexlite.bodies.leg`), and a seed. It is simulated with
the Hill muscle through the protocol's noise phase and two cycles of
twitches (every muscle twitched twice, 20 s apart, in a seeded random
order: :func:`reflexlite.protocol.cycled_schedule`), learned with the
thesis rule and compared with :func:`reflexlite.expected.predict` outside
its "either" entries, at the window each entry was read over (eq. 7's best
lag, ``predict(..., lag=learner.best_lag_)``): the twitch through the
muscle laws (``amplitude=2``) and the linear 1 N pulse.

Asserted: no opposite sign. Not asserted: "missing" entries (a predicted
sign the learner's threshold did not pass). Hypothesis is derandomized and
does not shrink (each step is a simulation), so CI runs the same 8 examples
(40 passed when tried). With narrower hip damping and other geometry ranges
(an earlier strategy), 2 of 8 examples had one entry at about 0.11 of the
largest response where the linear table had the other sign and the twitch
prediction was right: where a response nearly cancels, the Hill muscle's
force profile decides (:mod:`reflexlite.expected.twitch`).
"""

from dataclasses import replace

import numpy as np
import pytest
from hypothesis import Phase, given, settings
from hypothesis import strategies as st
from test_expected_prediction import random_leg as prediction_random_leg

from reflexlite.bodies import Chain, PlanarBody, leg_limb
from reflexlite.expected import predict
from reflexlite.learning import ConnectivityLearner
from reflexlite.model import BodyModel
from reflexlite.muscles import HillParams
from reflexlite.protocol import cycled_schedule
from reflexlite.simulation.simulate import simulate
from reflexlite.studies.morphology import length_disagreements


@st.composite
def random_leg(draw):
    """A random leg of ``tests/test_expected_prediction.py`` (geometry, masses, a random subset of the six muscles),
    its hip damped enough that the leg is still before the next twitch (bodies.leg's note on damping)."""
    limb = draw(prediction_random_leg()).limb("R")
    hip, knee = limb.chain.joints
    hip = replace(hip, damping=draw(st.floats(0.15, 0.4)), limits=(-0.5, 2.0))
    knee = replace(knee, limits=(-2.4, 0.17))
    limb = replace(limb, chain=Chain(limb.chain.segments, (hip, knee)))
    return PlanarBody((("R", limb),), name="random leg")


def learned(body, seed, cycles=2):
    """The thesis rule fitted on a cycled learning stage of ``body`` (Hill muscles)."""
    model = BodyModel(body, HillParams())
    plan = cycled_schedule(model.names, cycles, seed)
    schedule, rest_until, order = plan.schedule, plan.rest_until, [m for _, m in plan.twitches]
    assert set(order) == set(model.names.leg)  # every muscle twitched
    return ConnectivityLearner().fit(simulate(model, schedule), rest_until=rest_until)


# No shrinking: a shrink step is a simulation, and a failure is readable as it is.
@pytest.mark.slow
@settings(max_examples=8, deadline=None, derandomize=True, phases=[Phase.explicit, Phase.generate])
@given(body=random_leg(), seed=st.integers(0, 2**16))
def test_learned_length_signs_are_the_predicted_ones_on_random_legs(body, seed):
    fit = learned(body, seed)
    # eq. 9 sums each entry over the window of its best lag (eq. 7), which on a leg with many
    # muscles is often not 1: predict exactly that window, from the body alone, for the twitch
    # through the muscle laws (activation 2, the protocol's)
    twitch = predict(body, lag=fit.best_lag_, amplitude=2.0)
    got = length_disagreements(twitch, fit.Q_)
    assert got["wrong_signs"] == 0, (got, twitch.table())
    # and the linear 1 N pulse's table (the body alone, no muscle law)
    linear = predict(body, lag=fit.best_lag_)
    got = length_disagreements(linear, fit.Q_)
    assert got["wrong_signs"] == 0, (got, linear.table())


@pytest.mark.slow
def test_the_short_pulse_table_is_not_what_the_leg_learns():
    # the property can fail: on the default leg the inertial signs r_j^T M^-1 r_i differ from the
    # 0.5 s pulse's in 8 firm length entries, and the learner follows the pulse
    body = PlanarBody((("R", leg_limb()),))
    p = predict(body)
    fit = learned(body, seed=0)
    q = fit.Q_
    assert length_disagreements(predict(body, lag=fit.best_lag_, amplitude=2.0), q)["wrong_signs"] == 0
    cols = p.length_columns()
    firm = ~p.either[:, cols]
    assert int(np.sum(firm & (p.short_pulse[:, cols] != p.signs[:, cols]))) == 8
    wrong = np.sign(q[:, cols]) == -p.short_pulse[:, cols]
    assert int(np.sum(wrong & firm & (p.short_pulse[:, cols] != 0))) == 8
