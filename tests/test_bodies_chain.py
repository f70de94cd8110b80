"""Physics of the planar chain: equations of motion, energy, normal modes, equilibria, limits."""

import itertools
from dataclasses import replace

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.integrate import solve_ivp
from scipy.linalg import eigh
from scipy.optimize import brentq, root

from reflexlite.bodies import Chain, Joint, PlanarBody, Segment, frames, leg_limb
from reflexlite.bodies.leg import HIP, KNEE
from reflexlite.expected import linearize
from reflexlite.model import BodyModel
from reflexlite.model.ode import limb_rhs
from reflexlite.muscles import HillParams

G = 9.81
LEG = leg_limb()
UNDAMPED = leg_limb(hip=replace(HIP, damping=0.0), knee=replace(KNEE, damping=0.0))


def three_link():
    segs = tuple(Segment(f"s{k}", 0.3 + 0.05 * k, 1.0 - 0.2 * k, 0.12 + 0.02 * k, 0.01 * (k + 1)) for k in range(3))
    joints = tuple(Joint(f"j{k}", damping=0.02 * k, stiffness=0.3 * k, rest_angle=0.1 * k) for k in range(3))
    return Chain(segs, joints)


def hill_limb_rhs(limb, activation=None, gravity=G):
    """The limb's right-hand side with Hill muscles (and its laws, for the energy)."""
    activation = activation or {}
    hanging = limb.hanging_lengths(gravity)
    laws = [HillParams().bind(hanging[n]) for n in limb.all_names]
    kernels = [law.kernel(activation.get(n, 0.0), 0) for n, law in zip(limb.all_names, laws)]
    return limb_rhs(limb, gravity, kernels), laws


def total_energy(limb, laws, y, gravity=G):
    n = limb.chain.n_joints
    q, dq = y[:n], y[n : 2 * n]
    energy = limb.chain.kinetic_energy(q, dq) + limb.chain.potential_energy(q, gravity)
    lengths = limb.lengths(q)
    return energy + sum(law.elastic_energy(lengths[m]) for m, law in zip(limb.all_names, laws))


# -- the equations of motion ------------------------------------------------------------


def test_kinetic_energy_equals_that_of_the_moving_centres_of_mass():
    # T from the segments' centre-of-mass velocities (finite differences of positions)
    chain = three_link()
    rng = np.random.default_rng(1)
    for _ in range(5):
        q, dq = rng.uniform(-1.5, 1.5, 3), rng.uniform(-2, 2, 3)
        h = 1e-6
        energy = 0.0
        for k, seg in enumerate(chain.segments):
            pos = [np.array(chain.point_position(k + 1, (0.0, seg.com), q + s * h * dq)) for s in (-1, 1)]
            v = (pos[1] - pos[0]) / (2 * h)
            energy += 0.5 * seg.mass * v @ v + 0.5 * seg.com_inertia * np.sum(dq[: k + 1]) ** 2
        assert chain.kinetic_energy(q, dq) == pytest.approx(energy, rel=1e-8)
        assert 0.5 * dq @ chain.mass_matrix(q) @ dq == pytest.approx(energy, rel=1e-8)


@pytest.mark.parametrize("chain", [LEG.chain, three_link()], ids=["leg", "three-link"])
def test_accelerations_solve_lagrange_equations(chain):
    # M(q) ddq + C(q, dq) + dV/dq = tau with C from finite differences of M (Christoffel symbols)
    rng = np.random.default_rng(2)
    n, h = chain.n_joints, 1e-6
    for _ in range(5):
        q, dq, tau = rng.uniform(-1, 1, n), rng.uniform(-2, 2, n), rng.uniform(-0.5, 0.5, n)
        dM = [(chain.mass_matrix(q + h * e) - chain.mass_matrix(q - h * e)) / (2 * h) for e in np.eye(n)]
        coriolis = np.array([sum((dM[k][i, j] - 0.5 * dM[i][j, k]) * dq[j] * dq[k]
                                 for j in range(n) for k in range(n)) for i in range(n)])
        dV = np.array([(chain.potential_energy(q + h * e, G) - chain.potential_energy(q - h * e, G)) / (2 * h)
                       for e in np.eye(n)])
        damping = np.array([j.damping for j in chain.joints]) * dq
        ddq = chain.accelerations(q, dq, tau, G)
        np.testing.assert_allclose(chain.mass_matrix(q) @ ddq + coriolis + dV + damping, tau, atol=1e-7)


@pytest.mark.parametrize("chain", [Chain((LEG.chain.segments[0],), (KNEE,)), LEG.chain, three_link()],
                         ids=["one", "two", "three"])
def test_fast_scalar_law_equals_numpy_statement(chain):
    n = chain.n_joints
    kin, acc = chain.frames_law(), chain.dynamics_law(G)
    rng = np.random.default_rng(3)
    for _ in range(200):
        q, dq, tau = rng.uniform(-3, 3, n), rng.uniform(-5, 5, n), rng.uniform(-1, 1, n)
        F = kin(*q)
        assert np.allclose(np.array(F), np.array(frames(list(q), chain.lengths)), atol=1e-15)
        np.testing.assert_allclose(acc(F, *q, *dq, *tau), chain.accelerations(q, dq, tau, G), rtol=1e-11, atol=1e-11)


def test_limits_and_springs_of_the_scalar_law_match_the_operator_form():
    joint = Joint("j", damping=0.1, stiffness=0.7, rest_angle=-0.2, limits=(-0.5, 0.3), limit_stiffness=40.0)
    chain = Chain((Segment("s", 0.4, 1.0, 0.2),), (joint,))
    acc, kin = chain.dynamics_law(0.0), chain.frames_law()
    inertia = chain.mass_matrix([0.0])[0, 0]
    for q in np.linspace(-1, 1, 41):
        assert acc(kin(q), q, 0.4, 0.0)[0] * inertia == pytest.approx(float(joint.torque_law()(q, 0.4)), abs=1e-12)


# -- energy ---------------------------------------------------------------------------------


@pytest.mark.slow
def test_passive_undamped_leg_conserves_energy_over_ten_seconds():
    # gravity, the knee spring and the Hill muscles' passive springs; a large chaotic swing
    f, laws = hill_limb_rhs(UNDAMPED)
    y0 = np.array([0.6, -0.8, 1.0, -2.0])
    sol = solve_ivp(f, (0, 10), y0, method="DOP853", rtol=1e-12, atol=1e-12, dense_output=False,
                    t_eval=np.linspace(0, 10, 2001))
    assert sol.success
    energy = total_energy(UNDAMPED, laws, sol.y)
    drift = np.max(np.abs(energy - energy[0])) / energy[0]
    assert drift < 1e-6
    assert np.ptp(sol.y[1]) > 1.0  # the knee did swing


@pytest.mark.slow
def test_joint_limits_are_conservative():
    # thrown into the knee's hyperextension limit; the limit potential closes the energy balance
    f, laws = hill_limb_rhs(UNDAMPED)
    y0 = np.array([0.2, -0.3, 0.0, 9.0])
    sol = solve_ivp(f, (0, 5), y0, method="DOP853", rtol=1e-12, atol=1e-12, t_eval=np.linspace(0, 5, 2001))
    _, hi = KNEE.limits
    assert sol.y[1].max() > hi + 0.02  # inside the upper limit
    energy = total_energy(UNDAMPED, laws, sol.y)
    assert np.max(np.abs(energy - energy[0])) / energy[0] < 1e-6
    # without the limit potential the balance does not close
    bare = energy - sum(j.potential_energy(sol.y[k]) - 0.5 * j.stiffness * (sol.y[k] - j.rest_angle) ** 2
                        for k, j in enumerate(UNDAMPED.chain.joints))
    assert np.max(np.abs(bare - bare[0])) / bare[0] > 1e-3


def test_damping_dissipates_at_the_rate_of_the_damper():
    # the dissipated energy, integrated alongside as an extra state, closes the balance
    f, laws = hill_limb_rhs(LEG)
    b = np.array([j.damping for j in LEG.chain.joints])

    def g(t, y):
        return [*f(t, y[:4]), float(b @ (y[2:4] ** 2))]

    sol = solve_ivp(g, (0, 3), [0.3, -0.4, 0.0, 1.0, 0.0], method="DOP853", rtol=1e-12, atol=1e-13,
                    t_eval=np.linspace(0, 3, 301))
    energy = total_energy(LEG, laws, sol.y[:4])
    assert sol.y[4, -1] > 0.1 * energy[0]  # a good part of it was dissipated
    np.testing.assert_allclose(energy + sol.y[4], energy[0], rtol=1e-9)


# -- small oscillations and equilibria --------------------------------------------------------


def test_double_pendulum_of_point_masses_has_the_textbook_frequencies():
    # equal point masses m on equal massless rods L: w^2 = (g / L) (2 -+ sqrt 2)
    L = 0.5
    chain = Chain((Segment("a", L, 1.0, L, 0.0), Segment("b", L, 1.0, L, 0.0)), (Joint("j1"), Joint("j2")))
    K = np.diag([G * s for s in chain.first_moments])  # gravity stiffness in absolute angles
    S = np.tril(np.ones((2, 2)))
    w2 = eigh(S.T @ K @ S, chain.mass_matrix([0.0, 0.0]), eigvals_only=True)
    np.testing.assert_allclose(w2, G / L * np.array([2 - 2**0.5, 2 + 2**0.5]), rtol=1e-12)


def _measured_frequency(f, y_rest, mode, t_end):
    n = len(mode)
    y0 = y_rest.copy()
    y0[:n] += 1e-4 * mode / np.max(np.abs(mode))
    t = np.linspace(0, t_end, 40001)
    sol = solve_ivp(f, (0, t_end), y0, method="DOP853", rtol=1e-11, atol=1e-14, t_eval=t)
    x = sol.y[0] - y_rest[0]
    # zero crossings, located by linear interpolation
    k = np.nonzero(np.sign(x[:-1]) != np.sign(x[1:]))[0]
    crossings = t[k] - x[k] * (t[k + 1] - t[k]) / (x[k + 1] - x[k])
    return 0.5 / np.mean(np.diff(crossings))


@pytest.mark.parametrize("which", [0, 1])
def test_simulated_small_swing_oscillates_at_the_normal_mode_frequency(which):
    # undamped leg with its passive muscles: a swing started along one eigenvector
    lin = linearize(BodyModel(PlanarBody((("R", UNDAMPED),), gravity=G)), "R")
    w2, modes = eigh(0.5 * (lin.K + lin.K.T), lin.M)
    freq = np.sqrt(w2) / (2 * np.pi)
    f, _ = hill_limb_rhs(UNDAMPED)
    y_rest = np.concatenate([lin.q, [0.0, 0.0]])
    measured = _measured_frequency(f, y_rest, modes[:, which], 20.0 / freq[which])
    assert measured == pytest.approx(freq[which], rel=1e-4)


def test_linear_stiffness_is_symmetric_for_conservative_passive_forces():
    lin = linearize(BodyModel(PlanarBody((("R", LEG),), gravity=G)), "R")
    np.testing.assert_allclose(lin.K, lin.K.T, atol=1e-7)


def test_static_equilibrium_matches_the_end_of_a_damped_simulation():
    # constant activation of the rectus femoris; the leg settles where the root finder says
    # (damped more than the default leg, so that it settles within the run)
    limb = leg_limb(hip=replace(HIP, damping=0.5), knee=replace(KNEE, damping=0.5))
    activation = {"RF": 1.0, "E3": 0.5}
    f, _ = hill_limb_rhs(limb, activation)

    def static(q):
        out = np.array(f(0.0, np.concatenate([q, [0.0, 0.0]]))[2:])
        return limb.chain.mass_matrix(q) @ out  # torques, not accelerations

    q_star = root(static, [0.0, 0.0], tol=1e-14).x
    assert np.max(np.abs(static(q_star))) < 1e-12
    assert np.max(np.abs(q_star - LEG.chain.hanging_posture(G))) > 0.05  # the muscles moved it
    sol = solve_ivp(f, (0, 60), [0.0, 0.0, 0.0, 0.0], method="LSODA", rtol=1e-10, atol=1e-13)
    np.testing.assert_allclose(sol.y[:2, -1], q_star, atol=1e-7)
    np.testing.assert_allclose(sol.y[2:, -1], 0.0, atol=1e-7)


def test_hanging_posture_balances_gravity_and_the_knee_spring():
    q = LEG.chain.hanging_posture(G)
    np.testing.assert_allclose(LEG.chain.static_torques(q, G), 0.0, atol=1e-10)
    # one link with a spring: m g c sin q = -k (q - q0), solved by Brent's method
    joint = Joint("j", stiffness=1.5, rest_angle=0.6)
    chain = Chain((Segment("s", 0.4, 1.2, 0.2),), (joint,))
    expected = brentq(lambda x: -G * 1.2 * 0.2 * np.sin(x) - 1.5 * (x - 0.6), 0.0, 0.6, xtol=1e-15)
    assert chain.hanging_posture(G)[0] == pytest.approx(expected, abs=1e-10)
    knee = LEG.chain.hanging_posture(G)[1]
    assert KNEE.rest_angle < knee < 0.0  # the spring bends the knee a little; gravity straightens it


def test_results_converge_as_the_tolerance_tightens():
    f, _ = hill_limb_rhs(LEG, {"HF": 2.0})
    y0 = np.array([0.0, 0.0, 0.0, 0.0])
    end = {}
    for rtol in (1e-4, 1e-6, 1e-8, 1e-10, 1e-12):
        end[rtol] = solve_ivp(f, (0, 3), y0, method="DOP853", rtol=rtol, atol=rtol * 1e-2).y[:, -1]
    errors = [np.max(np.abs(end[r] - end[1e-12])) for r in (1e-4, 1e-6, 1e-8, 1e-10)]
    assert all(a > b for a, b in itertools.pairwise(errors))
    assert errors[-1] < 1e-8


# -- records ------------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("make", "match"),
    [
        (lambda: Segment("s", -0.1, 1.0, 0.1), "s.length"),
        (lambda: Segment("pelvis", 0.1, 1.0, 0.1), "name"),
        (lambda: Segment("s", 0.1, float("nan"), 0.1), "s.mass"),
        (lambda: Segment("s", 0.4, 1.0, 0.2, inertia=0.01, joint_inertia=0.06), "not both"),
        (lambda: Segment("s", 0.4, 1.0, 0.2, joint_inertia=0.01), "parallel-axis"),
        (lambda: Joint("j", limits=(0.3, -0.3)), "j.limits"),
        (lambda: Joint("j", damping=-1.0), "j.damping"),
        (lambda: Chain((), ()), "segments"),
        (lambda: Chain((Segment("s", 0.1, 1.0, 0.1),), ()), "joints"),
        (lambda: Chain((Segment("s", 0.1, 1.0, 0.1),) * 2, (Joint("a"), Joint("b"))), "unique"),
    ],
)
def test_bad_records_are_rejected_with_the_field_named(make, match):
    with pytest.raises(ValueError, match=match):
        make()


@settings(max_examples=40, deadline=None)
@given(
    lengths=st.lists(st.floats(0.1, 0.6), min_size=2, max_size=2),
    masses=st.lists(st.floats(0.2, 3.0), min_size=2, max_size=2),
    com=st.lists(st.floats(0.0, 1.0), min_size=2, max_size=2),
    q=st.lists(st.floats(-2.5, 2.5), min_size=2, max_size=2),
)
def test_mass_matrix_is_symmetric_positive_definite(lengths, masses, com, q):
    segs = tuple(Segment(f"s{k}", L, m, c * L) for k, (L, m, c) in enumerate(zip(lengths, masses, com)))
    chain = Chain(segs, (Joint("a"), Joint("b")))
    M = chain.mass_matrix(q)
    np.testing.assert_allclose(M, M.T, atol=1e-15)
    assert np.all(np.linalg.eigvalsh(M) > 0)
