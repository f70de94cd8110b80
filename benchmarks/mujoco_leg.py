"""A MuJoCo peer of any planar body, the six-muscle leg in particular (optional: needs ``mujoco``).

Built from a :class:`reflexlite.bodies.PlanarBody` the way :mod:`mujoco_peer`
builds the hip: per limb a chain of bodies on hinges (axis ``0 -1 0``, so
that MuJoCo's angle is reflexlite's: counter-clockwise in the x-z plane,
positive at the hip for flexion), each segment's mass, centre of mass and
inertia about it, the joints' damping, springs (``stiffness``/``springref``)
and limits (MuJoCo's constraint limits: not reflexlite's smooth cubic
potential, which MuJoCo cannot express); per muscle a spatial tendon through
sites at reflexlite's path points (via points included) carrying the Hill
muscle's passive spring, and a ``general`` actuator on it with gain
``-force_gain`` (no force-velocity term, as in the hip peer). Contacts off.

Stepped like the peer: 1 ms steps, ``mj_step(model, data, nstep=50)``
between 20 Hz samples, sensors read before the next command is written.
Run as a script to time the leg against the hip peer and learn on it::

    python benchmarks/mujoco_leg.py [--seed 0] [--n-smt 60]
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from reflexlite.bodies import PELVIS, PlanarBody, leg_body
from reflexlite.expected import linearize
from reflexlite.model import BodyModel
from reflexlite.muscles import HillParams
from reflexlite.recording.record import Recording

TIMESTEP = 0.001
STEPS_PER_SAMPLE = 50  # 20 Hz


def _chain_xml(side, limb, y0, sites):
    chain = limb.chain
    xml = ""
    for k in reversed(range(chain.n_joints)):
        seg, joint = chain.segments[k], chain.joints[k]
        pos = f"0 {y0!r} 0" if k == 0 else f"0 0 {-chain.segments[k - 1].length!r}"
        limits = ""
        if joint.limits is not None:
            limits = f' limited="true" range="{joint.limits[0]!r} {joint.limits[1]!r}"'
        inertia = max(seg.com_inertia, 1e-9)
        xml = (
            f'<body name="{side}{seg.name}" pos="{pos}">'
            f'<joint name="{side}{joint.name}" type="hinge" axis="0 -1 0" damping="{joint.damping!r}" '
            f'stiffness="{joint.stiffness!r}" springref="{joint.rest_angle!r}"{limits}/>'
            f'<inertial pos="0 0 {-seg.com!r}" mass="{seg.mass!r}" diaginertia="{inertia!r} {inertia!r} {inertia!r}"/>'
            f'<geom type="capsule" fromto="0 0 0 0 0 {-seg.length!r}" size="0.02" contype="0" conaffinity="0" mass="0"/>'
            + "".join(sites.get(k + 1, [])) + xml + "</body>"
        )
    return xml


def mjcf(body=None, hill=None):
    """MJCF text of ``body`` (default the six-muscle leg) with Hill passive springs and constant-gain pulls."""
    body = leg_body() if body is None else body
    hill = HillParams() if hill is None else hill
    world, bodies, tendons, actuators = [], [], [], []
    for i, (side, limb) in enumerate(body.limbs):
        y0 = 0.2 * (1 - 2 * (i % 2)) * (1 + i // 2)
        sites = {}
        hanging = limb.hanging_lengths(body.gravity)
        for m in limb.all_names:
            name = side + m
            refs = []
            for k, (frame, (a, b)) in enumerate(limb.path(m).points):
                site = f"{name}_{k}"
                refs.append(f'<site site="{site}"/>')
                if frame == PELVIS:
                    world.append(f'<site name="{site}" pos="{a!r} {y0!r} {b!r}" size="0.005"/>')
                else:
                    f = limb.chain.frame_index(frame)
                    sites.setdefault(f, []).append(f'<site name="{site}" pos="{a!r} 0 {-b!r}" size="0.005"/>')
            rest = hill.rest_fraction * hanging[m]
            tendons.append(f'<spatial name="t_{name}" stiffness="{hill.k_pe!r}" springlength="{rest!r}">'
                           + "".join(refs) + "</spatial>")
            actuators.append(f'<general name="a_{name}" tendon="t_{name}" gainprm="{-hill.force_gain!r}" '
                             'ctrllimited="false"/>')
        bodies.append(_chain_xml(side, limb, y0, sites))
    return (
        f'<mujoco model="reflexlite_{body.name}"><compiler angle="radian"/>'
        f'<option timestep="{TIMESTEP!r}" gravity="0 0 {-body.gravity!r}"/>'
        "<worldbody>" + "".join(world) + "".join(bodies) + "</worldbody>"
        "<tendon>" + "".join(tendons) + "</tendon>"
        "<actuator>" + "".join(actuators) + "</actuator></mujoco>"
    )


def build(body=None, hill=None):
    """``(MjModel, MjData)``, every limb at reflexlite's rest posture."""
    import mujoco

    body = leg_body() if body is None else body
    model = mujoco.MjModel.from_xml_string(mjcf(body, hill))
    data = mujoco.MjData(model)
    q = [linearize(BodyModel(PlanarBody((("R", limb),), gravity=body.gravity), hill or HillParams()), "R").q
         for _, limb in body.limbs]
    data.qpos[:] = np.concatenate(q)
    mujoco.mj_forward(model, data)
    return model, data


def run(schedule, body=None, hill=None):
    """Run a :class:`~reflexlite.simulation.Schedule` on the MuJoCo leg; ``(Recording, wall s of the stepping loop)``."""
    import mujoco

    body = leg_body() if body is None else body
    hill = HillParams() if hill is None else hill
    model, data = build(body, hill)
    names = [model.actuator(k).name[2:] for k in range(model.nu)]
    cols = [schedule.actuators.index(n) for n in names]
    legs = body.leg_actuators()
    ten = np.array([names.index(n) for n in legs])
    springlength = model.tendon_lengthspring[ten, 0].copy()
    n = round(schedule.duration / (TIMESTEP * STEPS_PER_SAMPLE)) + 1
    t = np.arange(n) * (TIMESTEP * STEPS_PER_SAMPLE)
    levels = schedule.level_at(np.minimum(t, schedule.duration))[:, cols]
    force, length = np.empty((n, len(legs))), np.empty((n, len(legs)))
    start = time.perf_counter()
    for k in range(n):
        L = data.ten_length[ten]
        length[k] = L
        force[k] = -data.actuator_force[ten] + hill.k_pe * (L - springlength)
        data.ctrl[:] = levels[k]
        if k < n - 1:
            mujoco.mj_step(model, data, nstep=STEPS_PER_SAMPLE)
    wall = time.perf_counter() - start
    rec = Recording(t, levels[:, ten], np.hstack([np.maximum(force, 0.0), length]),
                    tuple("M_" + a for a in legs), tuple("F_" + a for a in legs) + tuple("L_" + a for a in legs),
                    {"generator": "benchmarks.mujoco_leg", "mujoco": mujoco.__version__, "timestep": TIMESTEP})
    return rec, wall


def main(argv=None):
    """Run the MuJoCo leg and the learner from the command line (``--help`` lists the options)."""
    import mujoco_peer

    from reflexlite.expected import predict
    from reflexlite.learning import ConnectivityLearner
    from reflexlite.protocol import ProtocolParams, learning_schedule

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--n-smt", type=int, default=60)
    parser.add_argument("--rounds", type=int, default=3)
    args = parser.parse_args(argv)
    body = leg_body()
    plan = learning_schedule(ProtocolParams(n_smt=args.n_smt), args.seed, names=body.channels())
    hip_plan = learning_schedule(seed=args.seed)
    leg_walls, hip_walls = [], []
    for _ in range(args.rounds):  # interleaved, best of the rounds
        rec, wall = run(plan.schedule, body)
        leg_walls.append(wall)
        hip_walls.append(mujoco_peer.run(hip_plan.schedule)[1])
    leg_ms, hip_ms = 1e3 * min(leg_walls) / plan.schedule.duration, 1e3 * min(hip_walls) / hip_plan.schedule.duration
    print(f"MuJoCo leg: {leg_ms:.2f} ms of stepping per simulated s ({plan.schedule.duration:g} s simulated)")
    print(f"MuJoCo hip peer: {hip_ms:.2f} ms per simulated s; leg / hip = {leg_ms / hip_ms:.2f}")
    learner = ConnectivityLearner(threshold=0.05, max_lag=5).fit(rec, rest_until=plan.rest_until)
    prediction = predict(body)
    assert prediction.sensor_names == learner.sensor_names_ and prediction.motor_names == learner.motor_names_
    print("learned signs on the MuJoCo leg against the body's prediction:", prediction.compare(learner.Q_))
    cols = prediction.length_columns()
    same = prediction.same_limb[:, cols]
    learned = np.sign(learner.Q_[:, cols])
    print(f"same-leg length entries: learned differs from the 0.5 s prediction on "
          f"{int(np.sum((learned != prediction.signs[:, cols]) & same))}, from the short-pulse "
          f"(inertial) signs on {int(np.sum((learned != prediction.short_pulse[:, cols]) & same))} "
          f"of {int(same.sum())}")
    return learner, prediction


if __name__ == "__main__":
    main()
