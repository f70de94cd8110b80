"""Channel names: the hip's record, names from maps (not string slicing), and a second body's record."""

import pickle

import pytest

from reflexlite import BodyModel
from reflexlite.bodies.hip import HIP
from reflexlite.channels import Channels
from reflexlite.expected.thesis import thesis_table
from reflexlite.protocol import reflex_stimulus


def test_the_hip_has_the_thesis_channel_order():
    assert HIP.leg == ("RQ", "RB", "LQ", "LB") and HIP.external == ("RE1", "RE2", "LE1", "LE2")
    assert HIP.motor_names == ("M_RQ", "M_RB", "M_LQ", "M_LB")
    assert HIP.sensor_names == ("F_RQ", "F_RB", "F_LQ", "F_LB", "L_RQ", "L_RB", "L_LQ", "L_LB")
    assert dict(HIP.antagonist) == {"RQ": "RB", "RB": "RQ", "LQ": "LB", "LB": "LQ"}
    assert dict(HIP.stretcher) == {"RQ": "RE2", "RB": "RE1", "LQ": "LE2", "LB": "LE1"}
    assert BodyModel().names is HIP


def test_the_stretcher_map_is_the_geometry():
    """Each external muscle named as a stretcher does lengthen its leg muscle in the reflex stimulus."""
    from reflexlite import simulate

    for muscle in HIP.leg:
        rec = simulate(BodyModel(), reflex_stimulus(muscle))
        length = rec.channel(HIP.length(muscle))
        assert length.max() > length[0] + 0.005, muscle
        assert reflex_stimulus(muscle).column(HIP.stretcher[muscle]).max() > 0


def test_lookups_and_their_errors():
    assert HIP.muscle_of("L_LB") == "LB" and HIP.muscle_of("M_RQ") == "RQ" and HIP.muscle_of("F_RE2") == "RE2"
    assert HIP.limb_of("F_LQ") == "L" and HIP.limb_of("q_R") is None and HIP.limb_of(3) is None
    assert HIP.limb_muscles("R") == ("RQ", "RB")
    for call, arg in ((HIP.muscle_of, "M_RE1"), (HIP.muscle_of, "X_RQ"), (HIP.motor, "RE1"),
                      (HIP.force, "XX"), (HIP.limb_muscles, "K")):
        with pytest.raises(ValueError, match=repr(arg)):
            call(arg)


def test_the_record_is_immutable_hashable_and_pickles():
    with pytest.raises(AttributeError):
        HIP.leg = ()
    with pytest.raises(TypeError):
        HIP.antagonist["RQ"] = "LQ"
    same = pickle.loads(pickle.dumps(HIP))
    assert same == HIP and hash(same) == hash(HIP) and same.muscle_of("L_RQ") == "RQ"


def of_limbs(limbs, leg, external, *, antagonist, stretcher, label):
    """A record whose limbs carry the same muscles, named ``<limb><muscle>``."""
    def named(muscles):
        return tuple(side + m for side in limbs for m in muscles)

    def per_limb(mapping, prefix_values):
        return {side + m: (side + v if prefix_values else v) for side in limbs for m, v in mapping.items()}

    return Channels(named(leg), named(external), per_limb(antagonist, True), per_limb(stretcher, True),
                    {side + m: side for side in limbs for m in (*leg, *external)}, per_limb(label, False))


def knee_leg():
    """A two-joint, six-muscle leg per side (the six-muscle leg's muscles), named side first."""
    return of_limbs(
        ("R", "L"), ("HF", "HE", "KF", "KE", "HAM", "RF"), ("E1", "E2"),
        antagonist={"HF": "HE", "HE": "HF", "KF": "KE", "KE": "KF", "HAM": "RF", "RF": "HAM"},
        stretcher={"HF": "E1", "HE": "E2", "KF": "E1", "KE": "E2", "HAM": "E1", "RF": "E2"},
        label={m: m for m in ("HF", "HE", "KF", "KE", "HAM", "RF", "E1", "E2")})


def test_a_second_body_brings_its_own_names():
    leg = knee_leg()
    assert leg.motor_names[:3] == ("M_RHF", "M_RHE", "M_RKF") and len(leg.sensor_names) == 24
    assert leg.muscle_of("L_RHAM") == "RHAM" and leg.antagonist["LRF"] == "LHAM" and leg.limb["RHAM"] == "R"
    signs = thesis_table("hill", leg).on(leg.motor_names, leg.sensor_names).signs
    assert signs.shape == (12, 24) and (signs != 0).sum() == 36  # three connections per motor
    i, j = leg.motor_names.index("M_RHAM"), leg.sensor_names.index("L_RRF")
    assert signs[i, j] == -1  # reciprocal inhibition from the antagonist's length
    q = signs.astype(float)
    q[leg.motor_names.index("M_LKF"), leg.sensor_names.index("F_RKF")] = 0.1
    check = thesis_table("hill", leg).check(q, leg.motor_names, leg.sensor_names)
    assert check.cross_leg == 1 and check.false_connections == 1
    with pytest.raises(ValueError, match="M_RQ"):
        thesis_table("hill", leg).on( ("M_RQ",), leg.sensor_names).signs


@pytest.mark.parametrize("kwargs, message", [
    ({"antagonist": {"Q": "E1", "B": "Q"}}, "antagonist must map to"),
    ({"stretcher": {"Q": "E2"}}, "stretcher must map exactly"),
    ({"label": {"Q": "a", "B": "b", "E1": "c", "E2": "d", "X": "e"}}, "unexpected"),
])
def test_inconsistent_records_are_rejected(kwargs, message):
    maps = {"antagonist": {"Q": "B", "B": "Q"}, "stretcher": {"Q": "E2", "B": "E1"},
            "label": {"Q": "a", "B": "b", "E1": "c", "E2": "d"}}
    with pytest.raises(ValueError, match=message):
        of_limbs(("R",), ("Q", "B"), ("E1", "E2"), **{**maps, **kwargs})
    with pytest.raises(ValueError, match="distinct"):
        Channels(("RQ", "RQ"), (), {}, {}, {}, {})
