"""The six-muscle leg: names, proportions, moment arms, externals and what they stretch."""

from dataclasses import replace

import numpy as np
import pytest

from reflexlite.bodies import BODIES, Limb, PlanarBody, leg_body, leg_limb
from reflexlite.bodies.leg import EXTERNAL_MUSCLES, LEG_MUSCLES, LEG_STRETCHES, SHANK, THIGH
from reflexlite.expected import linearize, predict, stretch_response
from reflexlite.model import BodyModel

G = 9.81
BODY = leg_body()
LEG = BODY.limb("R")

#: Which way each muscle turns each joint (+ raises the angle: hip flexion, knee extension).
ACTIONS = {"HF": (+1, 0), "HE": (-1, 0), "KE": (0, +1), "KF": (0, -1), "RF": (+1, +1), "HAM": (-1, -1)}


def test_names_follow_the_thesis_side_first():
    assert BODY.sides == ("R", "L")
    assert LEG.muscle_names == LEG_MUSCLES and LEG.external_names == EXTERNAL_MUSCLES
    assert BODY.leg_actuators()[:6] == ("RHF", "RHE", "RKE", "RKF", "RRF", "RHAM")
    assert BODY.leg_actuators()[6:] == tuple("L" + m for m in LEG_MUSCLES)
    assert BODY.external_actuators() == tuple(s + e for s in "RL" for e in EXTERNAL_MUSCLES)
    p = predict(BODY)
    assert "M_RRF" in p.motor_names and "L_LHAM" in p.sensor_names and "F_LKE" in p.sensor_names
    assert BODY.split("LHAM") == ("L", "HAM")
    assert BODIES["leg"]().describe()["name"] == "leg"
    assert LEG.joint_channels("R") == (("q_Rhip", "q_Rknee"), ("dq_Rhip", "dq_Rknee"))
    assert BODIES["hip"]().limb("L").joint_channels("L") == (("q_L",), ("dq_L",))


@pytest.mark.parametrize("q", [(0.0, 0.0), (0.3, -0.6), (-0.2, -1.2)])
def test_every_muscle_acts_as_named_with_arms_of_a_few_cm(q):
    arms = LEG.moment_arms(np.array(q))
    for m, action in ACTIONS.items():
        for joint, sign in enumerate(action):
            if sign == 0:
                assert arms[m][joint] == 0.0
            else:
                assert np.sign(arms[m][joint]) == sign, (m, joint)
                assert 0.015 <= abs(arms[m][joint]) <= 0.09, (m, joint)


def test_proportions_are_human_like_at_the_thesis_scale():
    thigh, shank = LEG.chain.segments
    assert (thigh.length, thigh.mass) == (0.4, 1.2)  # the thesis's thigh
    assert shank.mass / thigh.mass == pytest.approx(0.061 / 0.100)  # Winter: shank and foot / thigh
    lengths = LEG.hanging_lengths(G)
    for m in LEG_MUSCLES:
        assert 0.2 <= lengths[m] <= 0.55
    assert lengths["RF"] > lengths["HF"] and lengths["HAM"] > lengths["HE"]  # two-joint muscles are longer
    lin = linearize(BodyModel(PlanarBody((("R", LEG),), gravity=G)), "R")
    low, high = lin.frequencies()
    assert 0.5 < low < 1.0 < high < 2.5  # the leg swings at about the thesis's 1 Hz


def test_rest_posture_is_inside_the_limits_and_the_knee_slightly_bent():
    q = linearize(BodyModel(PlanarBody((("R", LEG),), gravity=G)), "R").q
    for qk, joint in zip(q, LEG.chain.joints):
        lo, hi = joint.limits
        assert lo + 0.1 < qk < hi - 0.1
    assert -0.2 < q[1] < -0.02


def test_the_stretch_map_is_what_the_body_does():
    # each external lengthens exactly the muscles of LEG_STRETCHES by more than a tenth of its largest change
    response = stretch_response(BODY)
    for side in BODY.sides:
        for ext, changes in response[side].items():
            dl = np.array([changes[m] for m in LEG_MUSCLES])
            stretched = {m for m, d in zip(LEG_MUSCLES, dl) if d > 0.1 * np.max(np.abs(dl))}
            assert stretched == set(LEG_STRETCHES[ext]), ext
    for m in LEG_MUSCLES:
        assert len(LEG.stretchers(m)) >= 1  # every muscle can be stretched from outside


@pytest.mark.parametrize("variant", ["default", "heavy", "low gravity"])
def test_the_reflex_test_pulls_with_the_stretcher_that_lengthens_a_muscle_most(variant):
    # the channel names' choice (the limb linearised at its hanging posture) is the prediction's
    # (at the relaxed rest posture), on the leg and on variants where the choice changes
    heavy = {"thigh": replace(THIGH, mass=2 * THIGH.mass, inertia=2 * THIGH.inertia),
             "shank": replace(SHANK, mass=3 * SHANK.mass, inertia=3 * SHANK.inertia), "gravity": 3.0}
    body = {"default": BODY, "heavy": leg_body(**heavy), "low gravity": leg_body(gravity=0.5)}[variant]
    response, names = stretch_response(body), body.channels()
    for side, limb in body.limbs:
        for m in limb.muscle_names:
            most = max(limb.stretchers(m), key=lambda e: response[side][e][m])
            assert names.stretcher[side + m] == side + most, (variant, m)


def test_a_named_reflex_stretcher_is_used_and_must_stretch_its_muscle():
    with pytest.raises(ValueError, match="reflex_stretchers\\['HF'\\]: 'E3' does not stretch 'HF'"):
        Limb(LEG.chain, LEG.muscles, LEG.externals, LEG.stretches, reflex_stretchers={"HF": "E3"})
    named = Limb(LEG.chain, LEG.muscles, LEG.externals, LEG.stretches, reflex_stretchers={"HF": "E2"})
    body = PlanarBody((("R", named),))
    assert body.channels().stretcher["RHF"] == "RE2" != BODY.channels().stretcher["RHF"]
    same = PlanarBody.from_dict(body.describe())  # the choice survives a recording's metadata
    assert same == body and same.channels() == body.channels()


def test_bad_legs_are_rejected():
    with pytest.raises(ValueError, match="stretches\\['E1'\\]: 'XX'"):
        leg_limb(stretches={"E1": ("XX",)})
    with pytest.raises(ValueError, match="not an external muscle"):
        leg_limb(stretches={"E9": ("HF",)})
    with pytest.raises(ValueError, match="must be a Limb"):
        PlanarBody((("R", "leg"),))
    with pytest.raises(ValueError, match="unique"):
        PlanarBody((("R", LEG), ("R", LEG)))
    with pytest.raises(ValueError, match="unknown muscle 'QQ'"):
        LEG.path("QQ")


def test_inertia_alone_mispredicts_the_pairs_of_hip_and_two_joint_muscles():
    # the 0.5 s response against sign(r_j M^-1 r_i): per leg, 8 of 36 entries differ, and they are
    # exactly the pairings of a one-joint hip muscle with a two-joint muscle (gravity swings the leg back)
    p = predict(BODY)
    cols = p.length_columns()
    diff = (p.short_pulse[:, cols] != p.signs[:, cols]) & p.same_limb[:, cols]
    right = [BODY.split(m[2:]) for m in p.motor_names]
    pairs = {(right[i][1], BODY.split(p.sensor_names[cols[j]][2:])[1])
             for i, j in np.argwhere(diff) if right[i][0] == "R"}
    hip, two = ("HF", "HE"), ("RF", "HAM")
    assert pairs == {(a, b) for a in hip for b in two} | {(b, a) for a in hip for b in two}
    assert p.short_pulse_differences() == 2 * 8
    assert predict(leg_body(gravity=0.0)).short_pulse_differences() == 0  # without gravity: inertia and springs agree
