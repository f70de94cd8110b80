"""The MuJoCo leg (skipped without ``mujoco``): MuJoCo's dynamics are the chain's, and the learner on it.

Independent checks of :mod:`reflexlite.bodies` against MuJoCo's own
kinematics and dynamics (mass matrix, Coriolis and gravity forces, tendon
lengths and their Jacobians, at random states), and the thesis's learner on
a MuJoCo recording of the six-muscle leg against the body's predicted table.
The timing is in ``test_bench_bodies.py``.
"""

from dataclasses import replace

import numpy as np
import pytest

mujoco = pytest.importorskip("mujoco")

import mujoco_leg

from reflexlite.bodies import Chain, hip_body, leg_body
from reflexlite.expected import predict
from reflexlite.learning import ConnectivityLearner
from reflexlite.protocol import ProtocolParams, learning_schedule

BODIES = {"leg": leg_body(), "hip": hip_body()}


def _bare(chain):
    # the chain without damping, springs and limits: what MuJoCo's qfrc_bias holds
    return Chain(chain.segments, tuple(replace(j, damping=0.0, stiffness=0.0, limits=None) for j in chain.joints))


@pytest.mark.parametrize("name", list(BODIES))
def test_mujoco_dynamics_are_the_chains(name):
    body = BODIES[name]
    model, data = mujoco_leg.build(body)
    rng = np.random.default_rng(0)
    n = [limb.chain.n_joints for _, limb in body.limbs]
    starts = np.cumsum([0, *n])
    def tendon_lengths(qpos):
        data.qpos[:] = qpos
        mujoco.mj_forward(model, data)
        return data.ten_length.copy()

    for _ in range(20):
        qpos = rng.uniform(-1.2, 1.2, model.nq)
        h = 1e-6  # MuJoCo's tendon Jacobian, from its own lengths (ten_J is sparse in MuJoCo 4)
        jac = np.column_stack([(tendon_lengths(qpos + h * e) - tendon_lengths(qpos - h * e)) / (2 * h)
                               for e in np.eye(model.nq)])
        data.qpos[:] = qpos
        data.qvel[:] = rng.uniform(-3, 3, model.nv)
        mujoco.mj_forward(model, data)
        full = np.zeros((model.nv, model.nv))
        if hasattr(data, "qM"):  # MuJoCo 3
            mujoco.mj_fullM(model, full, data.qM)
        else:  # MuJoCo 4: mj_fullM(model, data, dst)
            mujoco.mj_fullM(model, data, full)
        for (side, limb), a, b in zip(body.limbs, starts, starts[1:]):
            q, dq = data.qpos[a:b], data.qvel[a:b]
            chain = _bare(limb.chain)
            M = chain.mass_matrix(q)
            np.testing.assert_allclose(full[a:b, a:b], M, rtol=1e-9, atol=1e-12)
            bias = -M @ chain.accelerations(q, dq, np.zeros(b - a), body.gravity)
            np.testing.assert_allclose(data.qfrc_bias[a:b], bias, rtol=1e-9, atol=1e-12)
            lengths, arms = limb.lengths(q), limb.moment_arms(q)
            for m in limb.all_names:
                t = model.tendon(f"t_{side}{m}").id
                assert data.ten_length[t] == pytest.approx(lengths[m], rel=1e-12)
                np.testing.assert_allclose(jac[t, a:b], -arms[m], rtol=1e-7, atol=1e-9)


@pytest.mark.parametrize("seed", [0])
def test_the_learner_on_the_mujoco_leg_finds_the_predicted_table(seed):
    body = leg_body()
    plan = learning_schedule(ProtocolParams(n_smt=60), seed, names=body.channels())
    rec, _ = mujoco_leg.run(plan.schedule, body)
    learner = ConnectivityLearner(threshold=0.05, max_lag=5).fit(rec, rest_until=plan.rest_until)
    prediction = predict(body)
    assert learner.sensor_names_ == prediction.sensor_names
    assert prediction.compare(learner.Q_)["correct"]
    # and it is the 0.5 s pulse response, not the inertial short-pulse table
    cols = prediction.length_columns()
    same = prediction.same_limb[:, cols]
    learned = np.sign(learner.Q_[:, cols])
    assert np.sum((learned != prediction.short_pulse[:, cols]) & same) > 0
