"""The body's ODE (reflexlite.model.ode): its specialised right-hand-side forms agree bit for bit."""

import numpy as np
import pytest

from reflexlite.bodies.paths import angle_law
from reflexlite.model import BodyModel, ode
from reflexlite.muscles import EccerobotParams, HillParams


def _hip_parts(muscle, activation):
    model = BodyModel(muscle=muscle)
    lm = model._limbs[0]
    a = model._activations(activation)
    kernels = [m.law.kernel(a[m.column], m.local) for m in lm.muscles]
    limb = lm.limb
    laws = [angle_law(p, limb.chain) for _, p in limb.muscles + limb.externals]
    (gs,), (h,) = (model.body.gravity * s for s in limb.chain.first_moments), limb.chain.joint_inertias
    return model, lm, tuple(zip(laws, kernels)), (gs, limb.chain.joints[0].damping, 1.0 / h)


@pytest.mark.parametrize("muscle", [HillParams(), EccerobotParams()])
def test_unrolled_hip_step_is_the_loop_bit_for_bit(muscle):
    rng = np.random.default_rng(3)
    for trial in range(20):
        activation = np.where(rng.random(8) < 0.4, rng.uniform(0.0, 3.0, 8), 0.0)
        model, lm, muscles, constants = _hip_parts(muscle, activation)
        assert len(muscles) == 4
        unrolled = ode._step_hip4(muscles, *constants, 0, 1)
        loop = ode._step_hip_loop(muscles, *constants, 0, 1)
        for _ in range(10):
            y = (model.rest_state()[model.limb_states[0]]
                 + rng.normal(0.0, 1.0, lm.n_states) * np.r_[0.8, 0.8, np.full(lm.n_states - 2, 1e-3)]).tolist()
            got, want = [0.0] * len(y), [0.0] * len(y)
            unrolled(y, got)
            loop(y, want)
            assert got == want


def test_the_loop_serves_other_muscle_counts():
    # three muscles through the loop == four unrolled, the fourth pulling with no force
    model, lm, muscles, constants = _hip_parts(HillParams(), np.array([1.0, 0, 0, 0, 0.5, 0, 0, 0]))
    silent = (muscles[3][0], lambda length, speed, y, dy: 0.0)
    three = ode._step_hip_loop(muscles[:3], *constants, 0, 1)
    four = ode._step_hip4(muscles[:3] + (silent,), *constants, 0, 1)
    y = [0.3, -0.7]
    got, want = [0.0, 0.0], [0.0, 0.0]
    three(y, got)
    four(y, want)
    assert got == want and got[1] != 0.0
