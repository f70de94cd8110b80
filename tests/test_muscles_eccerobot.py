"""The ECCEROBOT actuator (eqs. 2-5, Table 4.1): the cord slack and taut, the drive train, the fast kernel.
"""

import numpy as np
import pytest

from reflexlite.muscles import EccerobotParams, HillParams, muscle_params
from reflexlite.muscles.eccerobot import cord_force, efficiency, spool_acceleration

HILL = HillParams()
HYP = HillParams(force_velocity="hyperbolic")
ECC = EccerobotParams()


# -- Hill ------------------------------------------------------------------------------


def test_table_4_1_defaults():
    p = ECC
    assert (p.K, p.D, p.r, p.N, p.eta) == (10000.0, 500.0, 0.005, 100.0, 0.09618)
    assert (p.tau_CG, p.mu_G, p.J_G) == (0.001, 0.001, 2e-8)
    assert (p.K_T, p.J_M, p.mu_M, p.tau_CM) == (7.99e-3, 1e-6, 0.001, 0.001)


def test_cord_is_a_spring_damper_that_pulls_only_and_goes_slack():
    assert cord_force(1e-3, 0.0, ECC) == pytest.approx(10.0)
    assert cord_force(1e-3, 1e-3, ECC) == pytest.approx(10.0 + 0.5)
    # slack line: no force whatever the rate
    assert cord_force(-1e-3, 0.0, ECC) == 0.0
    assert cord_force(-1e-3, 1.0, ECC) == 0.0
    # a damper that would push does not
    assert cord_force(1e-4, -1.0, ECC) == 0.0


def test_gearbox_efficiency_depends_on_power_direction():
    # motor driving the spool (2 A, winding below its free speed of ~0.1 rad/s): eta
    assert efficiency(2.0, 0.05, ECC) == pytest.approx(ECC.eta, rel=1e-3)
    # load back-driving a motor with no current: 1/eta
    assert efficiency(0.0, -0.05, ECC) == pytest.approx(1 / ECC.eta, rel=1e-3)
    # a negative command driving backwards is still driving
    assert efficiency(-2.0, -0.05, ECC) == pytest.approx(ECC.eta, rel=1e-3)
    # spun faster than its free speed, the motor is driven even with current on
    assert efficiency(2.0, 1.0, ECC) == pytest.approx(1 / ECC.eta, rel=1e-3)
    back = EccerobotParams(driven_efficiency=ECC.eta)
    assert efficiency(0.0, -0.05, back) == pytest.approx(ECC.eta, rel=1e-3)


def test_spool_accelerates_with_the_command_sign():
    assert spool_acceleration(2.0, 0.0, 0.0, ECC) > 0
    assert spool_acceleration(-2.0, 0.0, 0.0, ECC) < 0
    # Winding at speed w, the spool stops accelerating where the line force
    # balances eqs 3-5 with the driving efficiency eta:
    # r F = N eta (K_T i - mu_M N w - tau_CM) - mu_G w - tau_CG   (Coulomb saturated)
    p, i, w = ECC, 2.0, 0.05
    sgn = w / np.hypot(w, p.friction_smoothing)
    balance = (p.N * p.eta * (p.K_T * i - p.mu_M * p.N * w - p.tau_CM * sgn) - p.mu_G * w - p.tau_CG * sgn) / p.r
    assert spool_acceleration(i, w, balance * 0.99, ECC) > 0
    assert spool_acceleration(i, w, balance * 1.01, ECC) < 0


def _creep_speed(params, pull):
    # spool speed at which a steady pull is balanced by the unpowered drive train
    from scipy.optimize import brentq

    return brentq(lambda w: spool_acceleration(0.0, w, pull, params), -100.0, 0.0, xtol=1e-12)


def test_unpowered_gearbox_is_not_back_drivable():
    # A 50 N pull on an unpowered actuator only creeps it: the line pays out
    # at under 10 um/s, against ~100x that with a back-drivable gearbox.
    locked = -_creep_speed(ECC, 50.0) * ECC.r
    free = -_creep_speed(EccerobotParams(driven_efficiency=ECC.eta), 50.0) * ECC.r
    assert 0 < locked < 1e-5
    assert free > 100 * locked


def test_muscle_params_lookup():
    assert isinstance(muscle_params("hill"), HillParams)
    assert muscle_params("eccerobot", K=5000.0).K == 5000.0
    with pytest.raises(ValueError, match="muscle must be one of"):
        muscle_params("rubber")
    with pytest.raises(ValueError, match="stiffness"):
        muscle_params("hill", stiffness=3.0)


@pytest.mark.parametrize(
    "kwargs, field",
    [
        ({"K": 0}, "K"),
        ({"r": -0.005}, "r"),
        ({"eta": 0.0}, "eta"),
        ({"eta": 1.5}, "eta"),
        ({"mu_M": float("nan")}, "mu_M"),
        ({"pretension": -1}, "pretension"),
        ({"driven_efficiency": 0.0}, "driven_efficiency"),
    ],
)
def test_bad_eccerobot_parameters_name_the_field(kwargs, field):
    with pytest.raises(ValueError, match=field):
        EccerobotParams(**kwargs)


@pytest.mark.parametrize("driven", [None, 0.09618])
def test_actuator_kernel_is_the_array_laws_bit_for_bit(driven):
    # the right-hand side's scalar form of eqs 2-5 must not drift from the readable functions
    from reflexlite.muscles.eccerobot import actuator_kernel

    params = EccerobotParams(driven_efficiency=driven)
    rng = np.random.default_rng(7)
    for _ in range(500):
        a, length, speed = rng.uniform(-3, 3), rng.uniform(0.30, 0.40), rng.normal(0, 0.05)
        phi, w = rng.normal(0, 0.02), rng.normal(0, 0.5) * (rng.random() < 0.8)
        free = 0.35
        y, dy = [phi, w], [0.0, 0.0]
        force = actuator_kernel(params, free, a, 0)(length, speed, y, dy)
        stretch = length - free + params.r * phi
        expected = cord_force(stretch, speed + params.r * w, params)
        assert force == expected
        assert dy == [w, spool_acceleration(a, w, expected, params)]
