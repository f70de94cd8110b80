"""SMT recordings of a MuJoCo muscle-actuated hip (optional: needs ``mujoco``).

A recording from *another simulator*, written in reflexlite's CSV format, the
way a user would bring one (issue 10, item 4). The hip is the planar two-leg
hip of :class:`reflexlite.bodies.hip.BodyParams` (thigh masses, inertias and muscle
attachment points), built in MJCF. Unlike :mod:`mujoco_peer` (a pull of
constant gain per unit activation), each leg muscle here is a MuJoCo
``muscle`` actuator on its spatial tendon:

- first-order activation dynamics, ``tau_act = 10 ms`` and
  ``tau_deact = 40 ms`` (MuJoCo scales both with the activation, after
  Millard et al. 2013);
- MuJoCo's active force-length curve (optimum at the hanging length), its
  force-velocity curve (zero at ``vmax`` optimal lengths per second of
  shortening, ``fvmax`` times the isometric force when lengthening fast) and
  its passive force beyond the optimal length;
- ``F_max = 150 N``.

The external muscles (stimuli and perturbations only) are plain pulls of
``external_force`` newtons per unit command.

The protocol is :func:`reflexlite.protocol.learning_schedule`; a command
``c`` of a leg muscle becomes the MuJoCo control (excitation)
``clip(c * excitation_per_command, 0, 1)``. The recording's motor columns
hold the commands.

Sampling convention (``convention``):

``"before"``
    Read the sensors, then write the command for the next sample interval
    (reflexlite's own convention and :mod:`mujoco_peer`'s): a command shows in
    the sensors one sample later.
``"after"``
    Write the command, step one sample interval, then read the sensors (the
    usual MuJoCo loop: ``data.ctrl = u; mj_step(...); read``): a force
    responds in the same sample as its command.

Run as a script to write recordings::

    python benchmarks/mujoco_muscle_hip.py OUT.csv [--convention after] [--seed 0]
        [--n-smt 20] [--smt-wait 10] [--rate 20] [--exact]

Forces are rounded to 0.1 mN and lengths to 1 um (a sensor's resolution,
:func:`quantize`; it keeps the committed fixtures small) unless ``--exact``. The fixtures
under ``tests/data/`` were written this way (see ``tests/data/README.md``).
"""

from __future__ import annotations

import argparse
import math
import xml.etree.ElementTree as ET
from dataclasses import dataclass

import mujoco_peer
import numpy as np

from reflexlite.bodies.hip import HIP, BodyParams, hip_limb
from reflexlite.protocol import ProtocolParams, learning_schedule
from reflexlite.recording.record import Recording

TIMESTEP = 0.001  # s, MuJoCo's integration step
CONVENTIONS = ("before", "after")


@dataclass(frozen=True)
class MuscleHip:
    """Parameters of the MuJoCo muscle hip (MuJoCo's ``muscle`` defaults unless noted).

    Parameters
    ----------
    f_max : float
        Peak isometric force in N.
    tau_act, tau_deact : float
        Activation and deactivation time constants in s.
    vmax : float
        Shortening speed at which the force vanishes, optimal lengths per s.
    fvmax : float
        Force plateau when lengthening, in units of the isometric force.
    fpmax : float
        Passive force at ``(1 + lmax) / 2`` optimal lengths, in units of ``f_max``.
    lmin, lmax : float
        Range of the active force-length curve, in optimal lengths.
    joint_damping : float
        Hip damping in N m s/rad. The default, 0.1 (reflexlite's legs: 0.03),
        lets a leg settle within the fixtures' 10 s waits (decay time
        ``2 I / damping`` = 1.3 s); with 0.03 the legs still swing by 0.4 mm
        when the next twitch starts, which shows up as connections across
        legs.
    excitation_per_command : float
        MuJoCo control (excitation, clipped to [0, 1]) per unit of a leg
        muscle's command. The default makes the protocol's twitch (command
        2) an excitation of 0.05: about 7 N of pull and a 3 cm shortening,
        the thesis's magnitudes.
    external_force : float
        Pull of an external muscle per unit command, N.
    """

    f_max: float = 150.0
    tau_act: float = 0.010
    tau_deact: float = 0.040
    vmax: float = 1.5
    fvmax: float = 1.2
    fpmax: float = 1.3
    lmin: float = 0.5
    lmax: float = 1.6
    joint_damping: float = 0.1
    excitation_per_command: float = 0.025
    external_force: float = 10.0


def mjcf(hip=None, body=None):
    """MJCF text of the muscle-actuated hip: :mod:`mujoco_peer`'s hip with MuJoCo muscles on the leg tendons."""
    hip = MuscleHip() if hip is None else hip
    body = BodyParams() if body is None else body
    root = ET.fromstring(mujoco_peer.mjcf(body))
    root.set("model", "reflexlite_muscle_hip")
    for joint in root.iter("joint"):
        joint.set("damping", repr(hip.joint_damping))
    for tendon in root.iter("spatial"):  # the muscle carries its own passive force
        for spring in ("stiffness", "springlength"):
            tendon.attrib.pop(spring, None)
    # MuJoCo's muscle maps tendon lengths in `lengthrange` onto `range` (0.75 to
    # 1.05 optimal lengths); put the optimum at the hanging length.
    lo_norm, hi_norm = 0.75, 1.05
    actuators = root.find("actuator")
    for k, general in enumerate(list(actuators)):
        name = general.get("name")[2:]
        if name not in HIP.leg:
            general.set("gainprm", repr(-hip.external_force))
            general.set("ctrllimited", "true")
            general.set("ctrlrange", "0 1e6")
            continue
        hanging = float(hip_limb(body.leg(name[0])).lengths([0.0])[name[1:]])
        muscle = ET.Element("muscle", {
            "name": general.get("name"), "tendon": general.get("tendon"), "force": repr(hip.f_max),
            "timeconst": f"{hip.tau_act!r} {hip.tau_deact!r}", "range": f"{lo_norm} {hi_norm}",
            "lengthrange": f"{lo_norm * hanging!r} {hi_norm * hanging!r}", "lmin": repr(hip.lmin),
            "lmax": repr(hip.lmax), "vmax": repr(hip.vmax), "fpmax": repr(hip.fpmax), "fvmax": repr(hip.fvmax),
        })
        actuators.remove(general)
        actuators.insert(k, muscle)
    return ET.tostring(root, encoding="unicode")


def record(schedule, *, convention="after", sample_rate=20.0, hip=None, body=None):
    """Run ``schedule`` on the muscle hip and return the :class:`~reflexlite.recording.record.Recording`.

    Parameters
    ----------
    schedule : reflexlite.simulation.schedule.Schedule
        Commands of the eight actuators (e.g. from :func:`reflexlite.protocol.learning_schedule`).
    convention : {"after", "before"}
        When the sensors are read relative to the new command (module docstring).
    sample_rate : float
        Samples per second; ``1 / (sample_rate * TIMESTEP)`` must be an integer.
    hip : MuscleHip, optional
    body : reflexlite.bodies.hip.BodyParams, optional

    Returns
    -------
    Recording
        Motors ``M_X`` (the commands of ``schedule``); sensors ``F_X`` (the
        muscle's pull in N, active plus passive) and ``L_X`` (its length in
        m), X in RQ, RB, LQ, LB.
    """
    import mujoco

    if convention not in CONVENTIONS:
        raise ValueError(f"convention must be one of {CONVENTIONS}, got {convention!r}")
    steps = 1.0 / (sample_rate * TIMESTEP)
    if abs(steps - round(steps)) > 1e-9 or round(steps) < 1:
        raise ValueError(f"sample_rate {sample_rate!r} Hz is not a whole number of {TIMESTEP} s steps")
    steps = round(steps)
    hip = MuscleHip() if hip is None else hip
    model = mujoco.MjModel.from_xml_string(mjcf(hip, body))
    data = mujoco.MjData(model)
    names = [model.actuator(k).name[2:] for k in range(model.nu)]
    columns = [HIP.actuators.index(n) for n in names]  # schedule column of each MuJoCo actuator
    leg = np.array([names.index(n) for n in HIP.leg])
    is_leg = np.isin(np.arange(model.nu), leg)
    tendon = np.array([model.actuator_trnid[k, 0] for k in leg])

    period = steps * TIMESTEP
    n = round(schedule.duration / period) + 1
    t = np.arange(n) * period
    levels = schedule.level_at(np.minimum(t, schedule.duration))[:, columns]
    ctrl = np.where(is_leg, np.clip(levels * hip.excitation_per_command, 0.0, 1.0), levels)
    force = np.empty((n, len(leg)))
    length = np.empty((n, len(leg)))
    mujoco.mj_forward(model, data)
    for k in range(n):
        if convention == "after":
            data.ctrl[:] = ctrl[k]
            mujoco.mj_step(model, data, nstep=steps)
        force[k] = -data.actuator_force[leg]
        length[k] = data.ten_length[tendon]
        if convention == "before":
            data.ctrl[:] = ctrl[k]
            mujoco.mj_step(model, data, nstep=steps)
    meta = {
        "generator": "benchmarks.mujoco_muscle_hip",
        "mujoco": mujoco.__version__,
        "timestep": TIMESTEP,
        "convention": convention,
    }
    return Recording(t, levels[:, leg], np.hstack([force, length]), HIP.motor_names, HIP.sensor_names, meta)


def quantize(recording, force_resolution=1e-4, length_resolution=1e-6):
    """``recording`` with forces and lengths rounded to a sensor's resolution (N and m; 0: exact)."""
    sensor = recording.sensor.copy()
    for prefix, step in (("F_", force_resolution), ("L_", length_resolution)):
        if step:
            cols = [j for j, name in enumerate(recording.sensor_names) if name.startswith(prefix)]
            sensor[:, cols] = np.round(sensor[:, cols] / step) * step
    return Recording(recording.time, recording.motor, sensor, recording.motor_names,
                     recording.sensor_names, recording.metadata)


def fixture(convention, *, seed=0, n_smt=20, smt_wait=10.0, sample_rate=20.0, quantized=True, hip=None):
    """A short SMT recording of the muscle hip: the protocol of the fixtures in ``tests/data/``.

    Returns ``(recording, plan)``; ``quantized`` rounds the sensors with :func:`quantize`.
    """
    params = ProtocolParams(n_smt=n_smt, smt_wait=smt_wait)
    plan = learning_schedule(params, seed)
    rec = record(plan.schedule, convention=convention, sample_rate=sample_rate, hip=hip)
    return (quantize(rec) if quantized else rec), plan


def _main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("out", help="output recording (.csv or .npz)")
    parser.add_argument("--convention", choices=CONVENTIONS, default="after")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--n-smt", type=int, default=20)
    parser.add_argument("--smt-wait", type=float, default=10.0)
    parser.add_argument("--rate", type=float, default=20.0)
    parser.add_argument("--exact", action="store_true", help="do not round to the sensor resolution")
    args = parser.parse_args(argv)
    rec, plan = fixture(args.convention, seed=args.seed, n_smt=args.n_smt, smt_wait=args.smt_wait,
                        sample_rate=args.rate, quantized=not args.exact)
    rec.save(args.out)
    print(f"wrote {args.out}: {rec.n_samples} samples, {rec.duration:g} s, rest phase until "
          f"{plan.rest_until:g} s ({math.ceil(plan.rest_until * args.rate)} samples)")


if __name__ == "__main__":
    _main()
