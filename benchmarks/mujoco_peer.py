"""A MuJoCo peer of reflexlite's Hill hip, for the benchmarks (optional: needs ``mujoco``).

The same planar two-leg hip, built in MJCF: per leg a thigh body on a hinge
(mass, centre of mass and hip inertia of :class:`reflexlite.bodies.hip.LegParams`'s
defaults, the same joint damping), and per muscle a spatial tendon between
sites at reflexlite's attachment points carrying the passive spring of the
Hill muscle (stiffness ``k_pe`` with rest length ``rest_fraction`` times the
hanging length, as in reflexlite). The four leg muscles and the four external
ones are ``general`` actuators on their tendons with a gain of
``-force_gain`` (3 N of pull per unit activation, the Hill muscle's isometric
force). MuJoCo has no ``1 / (1 + C v^2)`` force-velocity term, so the peer's
twitch pulls at the isometric force throughout: the same signs, larger swings.

It is stepped the way a MuJoCo user would: 1 ms steps with
``mj_step(model, data, nstep=50)`` between 20 Hz samples, reading the sensors
before writing the next command (reflexlite's sampling convention), under the
schedule of :func:`reflexlite.protocol.learning_schedule` sampled at each
50 ms step.
"""

from __future__ import annotations

import time

import numpy as np

from reflexlite.bodies.hip import HIP, SIDES, BodyParams, hip_limb
from reflexlite.model import BodyModel
from reflexlite.muscles import HillParams
from reflexlite.recording.record import Recording

TIMESTEP = 0.001
STEPS_PER_SAMPLE = 50  # 20 Hz


def mjcf(body=None, hill=None):
    """MJCF text of the hip (Hill muscles reduced to a pull of ``force_gain`` per unit activation)."""
    body = BodyParams() if body is None else body
    hill = HillParams() if hill is None else hill
    worldsites, bodies, tendons, actuators = [], [], [], []
    for i, side in enumerate(SIDES):
        leg = body.leg(side)
        y0 = 0.2 * (1 if i == 0 else -1)  # legs side by side; contacts are off
        icom = leg.hip_inertia - leg.mass * leg.com_distance**2
        sites = []
        hanging = hip_limb(leg).lengths([0.0])  # every path's length with the leg hanging
        for m in leg.muscle_names():
            name = side + m
            (ox, oy), (u, v) = leg.attachments(m)
            worldsites.append(f'<site name="o_{name}" pos="{ox!r} {y0!r} {oy!r}" size="0.005"/>')
            sites.append(f'<site name="i_{name}" pos="{u!r} 0 {-v!r}" size="0.005"/>')
            rest = hill.rest_fraction * float(hanging[m])
            tendons.append(
                f'<spatial name="t_{name}" stiffness="{hill.k_pe!r}" springlength="{rest!r}">'
                f'<site site="o_{name}"/><site site="i_{name}"/></spatial>'
            )
            actuators.append(
                f'<general name="a_{name}" tendon="t_{name}" gainprm="{-hill.force_gain!r}" '
                f'ctrllimited="false"/>'
            )
        bodies.append(
            f'<body name="thigh_{side}" pos="0 {y0!r} 0">'
            f'<joint name="hip_{side}" type="hinge" axis="0 -1 0" damping="{leg.damping!r}"/>'
            f'<inertial pos="0 0 {-leg.com_distance!r}" mass="{leg.mass!r}" '
            f'diaginertia="{icom!r} {icom!r} {icom!r}"/>'
            f'<geom type="capsule" fromto="0 0 0 0 0 {-leg.length!r}" size="0.02" contype="0" conaffinity="0" mass="0"/>'
            + "".join(sites) + "</body>"
        )
    return (
        '<mujoco model="reflexlite_hip">'
        f'<option timestep="{TIMESTEP!r}" gravity="0 0 {-body.gravity!r}"/>'
        "<worldbody>" + "".join(worldsites) + "".join(bodies) + "</worldbody>"
        "<tendon>" + "".join(tendons) + "</tendon>"
        "<actuator>" + "".join(actuators) + "</actuator>"
        "</mujoco>"
    )


def build(body=None, hill=None):
    """``(MjModel, MjData)`` of the hip, legs at reflexlite's rest angles."""
    import mujoco

    model = mujoco.MjModel.from_xml_string(mjcf(body, hill))
    data = mujoco.MjData(model)
    rest = BodyModel(body, hill).rest_state()
    data.qpos[:] = [rest[0], rest[2]]
    mujoco.mj_forward(model, data)
    return model, data


def run(schedule, body=None, hill=None):
    """Run ``schedule`` and return ``(Recording, wall_seconds_of_the_stepping_loop)``.

    Sensors as in reflexlite: ``F_X`` the muscle's pull (actuator pull plus
    passive spring, N) and ``L_X`` its tendon length (m), thesis channel order.
    """
    import mujoco

    hill = HillParams() if hill is None else hill
    model, data = build(body, hill)
    names = [a[2:] for a in (model.actuator(k).name for k in range(model.nu))]
    act_cols = [HIP.actuators.index(n) for n in names]  # schedule column of each MuJoCo actuator
    leg_names = [m[2:] for m in HIP.motor_names]
    ten = np.array([names.index(n) for n in leg_names])
    springlength = model.tendon_lengthspring[ten, 0].copy()
    n = int(round(schedule.duration / (TIMESTEP * STEPS_PER_SAMPLE))) + 1
    t = np.arange(n) * (TIMESTEP * STEPS_PER_SAMPLE)
    levels = schedule.level_at(np.minimum(t, schedule.duration))[:, act_cols]
    motor = levels[:, ten]
    force = np.empty((n, 4))
    length = np.empty((n, 4))
    k_pe = hill.k_pe
    start = time.perf_counter()
    for k in range(n):
        # read, then write the command for the next 50 ms
        L = data.ten_length[ten]
        length[k] = L
        force[k] = -data.actuator_force[ten] + k_pe * (L - springlength)
        data.ctrl[:] = levels[k]
        if k < n - 1:
            mujoco.mj_step(model, data, nstep=STEPS_PER_SAMPLE)
    wall = time.perf_counter() - start
    sensor = np.hstack([np.maximum(force, 0.0), length])
    meta = {"generator": "benchmarks.mujoco_peer", "mujoco": mujoco.__version__, "timestep": TIMESTEP}
    return Recording(t, motor, sensor, HIP.motor_names, HIP.sensor_names, meta), wall


if __name__ == "__main__":
    from reflexlite.expected.thesis import thesis_table
    from reflexlite.learning import ConnectivityLearner
    from reflexlite.protocol import learning_schedule

    plan = learning_schedule(seed=0)
    rec, wall = run(plan.schedule)
    print(f"MuJoCo peer: {plan.schedule.duration:g} s simulated in {wall:.3f} s ({plan.schedule.duration / wall:.0f}x real time)")
    learner = ConnectivityLearner(threshold=0.05, max_lag=5).fit(rec, rest_until=plan.rest_until)
    print(learner.table("Q"))
    print("Hill sign pattern recovered:", thesis_table("hill").check(learner.Q_, learner.motor_names_, learner.sensor_names_).correct)
