"""The MuJoCo peer, timed in the same run as reflexlite (skipped without ``mujoco``)."""

import pytest

pytest.importorskip("mujoco")

import mujoco_peer

from reflexlite.expected.thesis import thesis_table
from reflexlite.learning import ConnectivityLearner


@pytest.mark.benchmark(group="learning stage")
def test_exp1_mujoco_peer(benchmark, exp1_plan):
    walls = []

    def once():
        rec, wall = mujoco_peer.run(exp1_plan.schedule)
        walls.append(wall)
        return rec

    benchmark.extra_info.update(simulated_s=exp1_plan.schedule.duration, model="mujoco peer", method="mj_step nstep=50")
    rec = benchmark.pedantic(once, rounds=3, iterations=1, warmup_rounds=0)
    benchmark.extra_info["stepping_loop_s"] = sorted(walls)[len(walls) // 2]
    learner = ConnectivityLearner(threshold=0.05, max_lag=5).fit(rec, rest_until=exp1_plan.rest_until)
    check = thesis_table("hill").check(learner.Q_, learner.motor_names_, learner.sensor_names_)
    benchmark.extra_info.update(
        learner_A=learner.A_.tolist(), learner_Q=[[round(x, 4) for x in row] for row in learner.Q_.tolist()],
        motors=list(learner.motor_names_), sensors=list(learner.sensor_names_), hill_signs_recovered=bool(check.correct),
    )
    assert check.correct  # the cross-check: the learner finds the Hill pattern in MuJoCo's recording too
