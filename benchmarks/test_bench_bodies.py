"""The chain's right-hand side and the MuJoCo leg's stepping, timed in one run.

``right-hand side (bodies)``: one call of a limb's right-hand side
(:func:`reflexlite.model.ode.limb_rhs`, Hill muscles, one leg muscle
active), 1,000 calls a round, for the six-muscle leg (two joints, six
muscles and four externals) and the thesis's hip as a body (one joint, two
muscles, two externals), next to :class:`reflexlite.model.BodyModel`'s
right-hand side of both legs. ``MuJoCo leg``: the stepping loop of
:mod:`mujoco_leg` per simulated second, next to the hip peer on Experiment
1's schedule.
"""

import numpy as np
import pytest

from reflexlite.bodies import hip_body, leg_body
from reflexlite.expected import linearize
from reflexlite.model import BodyModel


def limb_rhs(body, active):
    # the right limb's right-hand side with Hill muscles, muscle ``active`` at activation 2
    model = BodyModel(body)
    a = np.zeros(len(model.names.actuators))
    a[model.names.actuators.index("R" + active)] = 2.0
    q = linearize(model, "R").q
    y = np.concatenate([q + 0.01, np.full(len(q), 0.05)])
    return model.limb_rhs(0, a), y


@pytest.mark.benchmark(group="right-hand side (bodies)")
@pytest.mark.parametrize("case", ["leg limb", "hip limb", "BodyModel both legs"])
def test_rhs_call(benchmark, case):
    if case == "BodyModel both legs":
        model = BodyModel()
        a = np.zeros(8)
        a[0] = 2.0
        f, y = model.rhs(a), model.rest_state() + 0.01
    else:
        f, y = limb_rhs(leg_body() if case == "leg limb" else hip_body(), "HF" if case == "leg limb" else "Q")
    benchmark.extra_info.update(case=case, calls_per_round=1000)
    benchmark.pedantic(lambda: [f(0.0, y) for _ in range(1000)], rounds=20, iterations=1, warmup_rounds=2)


@pytest.mark.benchmark(group="MuJoCo leg")
@pytest.mark.parametrize("which", ["leg", "hip peer"])
def test_mujoco_stepping(benchmark, exp1_plan, which):
    pytest.importorskip("mujoco")
    import mujoco_leg
    import mujoco_peer

    from reflexlite.protocol import ProtocolParams, learning_schedule

    walls = []
    if which == "leg":
        plan = learning_schedule(ProtocolParams(n_smt=30), 0, names=leg_body().channels())
        duration = plan.schedule.duration

        def once():
            walls.append(mujoco_leg.run(plan.schedule)[1])
    else:
        duration = exp1_plan.schedule.duration

        def once():
            walls.append(mujoco_peer.run(exp1_plan.schedule)[1])

    benchmark.pedantic(once, rounds=3, iterations=1, warmup_rounds=0)
    benchmark.extra_info.update(simulated_s=duration, stepping_loop_s=min(walls),
                                ms_per_simulated_s=1e3 * min(walls) / duration)
