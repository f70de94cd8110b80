"""Geometry of the hip: path length, lengthening speed, moment arm, parameter checks."""

import numpy as np
import pytest
from hip_oracle import lengthening_speed, moment_arm, path_length
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from reflexlite.bodies.hip import BodyParams, LegParams

LEG = LegParams()
MUSCLES = LEG.muscle_names()
Q_GRID = np.linspace(-0.8, 0.8, 33)

coord = st.floats(-0.5, 0.5, allow_nan=False)


def _fd_derivative(origin, insertion, q, h=1e-6):
    return (path_length(origin, insertion, q + h) - path_length(origin, insertion, q - h)) / (2 * h)


@pytest.mark.parametrize("muscle", MUSCLES)
def test_moment_arm_is_minus_derivative_of_path_length(muscle):
    origin, insertion = LEG.attachments(muscle)
    fd = _fd_derivative(origin, insertion, Q_GRID)
    np.testing.assert_allclose(moment_arm(origin, insertion, Q_GRID), -fd, rtol=1e-7, atol=1e-9)


@settings(max_examples=60, deadline=None)
@given(ox=coord, oy=coord, u=coord, v=coord, q=st.floats(-1.5, 1.5))
def test_moment_arm_matches_finite_differences_for_any_geometry(ox, oy, u, v, q):
    origin, insertion = (ox, oy), (u, v)
    with np.errstate(all="ignore"):
        # the derivative of |x| is ill-conditioned near the kink
        assume(path_length(origin, insertion, q) > 1e-2)
    fd = _fd_derivative(origin, insertion, q)
    assert moment_arm(origin, insertion, q) == pytest.approx(-fd, rel=1e-6, abs=1e-8)


def test_lengthening_speed_is_chain_rule_and_matches_trajectory():
    origin, insertion = LEG.attachments("Q")
    t = np.linspace(0, 1, 2001)
    q, dq = 0.4 * np.sin(3 * t), 1.2 * np.cos(3 * t)
    speed = lengthening_speed(origin, insertion, q, dq)
    numeric = np.gradient(path_length(origin, insertion, q), t)
    np.testing.assert_allclose(speed[5:-5], numeric[5:-5], atol=2e-6)


def test_default_magnitudes_match_the_thesis():
    # leg muscles of 30-40 cm on opposite sides of the hip
    for m in ("Q", "B"):
        assert 0.30 <= path_length(*LEG.attachments(m), 0.0) <= 0.40
    arm_q, arm_b = (moment_arm(*LEG.attachments(m), 0.0) for m in ("Q", "B"))
    assert arm_q > 0 > arm_b
    # flexing the hip shortens the Quadriceps and lengthens the Biceps
    assert path_length(*LEG.attachments("Q"), 0.2) < path_length(*LEG.attachments("Q"), 0.0)
    assert path_length(*LEG.attachments("B"), 0.2) > path_length(*LEG.attachments("B"), 0.0)
    # Ext1 pulls forward (flexes), Ext2 pulls back
    assert moment_arm(*LEG.attachments("E1"), 0.0) > 0 > moment_arm(*LEG.attachments("E2"), 0.0)


def test_default_inertia_is_a_uniform_rod_and_follows_replaced_fields():
    from dataclasses import replace

    leg = replace(LegParams(), mass=2.0, length=0.5)
    assert leg.hip_inertia == pytest.approx(2.0 * 0.5**2 / 3)


@pytest.mark.parametrize(
    "kwargs, field",
    [
        ({"mass": -1.0}, "mass"),
        ({"mass": float("nan")}, "mass"),
        ({"mass": "1.2"}, "mass"),
        ({"mass": True}, "mass"),
        ({"length": 0.0}, "length"),
        ({"length": float("inf")}, "length"),
        ({"com_distance": -0.1}, "com_distance"),
        ({"damping": -0.01}, "damping"),
        ({"inertia": 1e-6}, "inertia"),
        ({"quadriceps_origin": (0.1, 0.2, 0.3)}, "quadriceps_origin"),
        ({"biceps_insertion": (float("nan"), 0.2)}, "biceps_insertion"),
        ({"ext1_anchor": "front"}, "ext1_anchor"),
        ({"biceps_origin": (0.08, 0.10), "biceps_insertion": (0.08, 0.25)}, "opposite sides"),
    ],
)
def test_bad_leg_parameters_name_the_field(kwargs, field):
    with pytest.raises(ValueError, match=field):
        LegParams(**kwargs)


def test_bad_body_parameters_name_the_field():
    with pytest.raises(ValueError, match="gravity"):
        BodyParams(gravity=-9.81)
    with pytest.raises(ValueError, match="right"):
        BodyParams(right={"mass": 1.0})
    with pytest.raises(ValueError, match="side"):
        BodyParams().leg("X")
    with pytest.raises(ValueError, match="muscle"):
        LEG.attachments("Q2")


def test_records_are_immutable():
    with pytest.raises(AttributeError):
        LEG.mass = 3.0
