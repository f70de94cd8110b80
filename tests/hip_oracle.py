"""The hip model of reflexlite 99cd07a, frozen: the oracle the body model's hip is checked against.

The hip was once its own model, written for one hinge per leg, with its
straight-path geometry in closed form; it is now an instance of the general
body model. This copy of that code, unchanged but for its names and imports,
is what ``tests/test_bodies_hip.py`` compares the body model with, bit for
bit. Its path geometry is the package's closed-form hinge law
(:func:`reflexlite.bodies.paths.hinge_law`, as it was then); the other tests
use it, through :func:`path_length` and :func:`moment_arm`, as a reference
for the general chain paths the body model builds.
"""

import json
import math
from dataclasses import asdict

import numpy as np
from scipy.optimize import brentq

from reflexlite.bodies.hip import HIP, SIDES, BodyParams
from reflexlite.bodies.paths import hinge_law as path_law
from reflexlite.muscles import MUSCLE_MODELS, HillParams

# -- the hip's straight-path geometry, in closed form ----------------------------------

def _path(origin, insertion, q):
    q = np.asarray(q, dtype=float)
    return path_law(origin, insertion)(np.cos(q), np.sin(q))


def insertion_position(insertion, q):
    """World position of a thigh point at hip angle ``q``.

    Parameters
    ----------
    insertion : (float, float)
        Thigh coordinates ``(u, v)`` of the point in metres.
    q : float or array_like
        Hip angle in radians.

    Returns
    -------
    x, y : float or ndarray
        World coordinates in metres.
    """
    u, v = insertion
    c, s = np.cos(q), np.sin(q)
    return u * c + v * s, u * s - v * c


def path_length(origin, insertion, q):
    """Length of a straight-line muscle path, in metres.

    Parameters
    ----------
    origin : (float, float)
        World point (relative to the hip) where the muscle starts.
    insertion : (float, float)
        Thigh point ``(u, v)`` where it ends.
    q : float or array_like
        Hip angle in radians.

    Returns
    -------
    float or ndarray
        The length, shaped like ``q``.
    """
    return _path(origin, insertion, q)[0]


def lengthening_speed(origin, insertion, q, dq):
    """Rate of change of the path length, in m/s (positive when lengthening).

    Parameters
    ----------
    origin, insertion : (float, float)
        As for :func:`path_length`.
    q, dq : float or array_like
        Hip angle (rad) and angular velocity (rad/s).

    Returns
    -------
    float or ndarray
        The lengthening speed, shaped like ``q`` and ``dq`` broadcast.
    """
    return _path(origin, insertion, q)[1] * np.asarray(dq, dtype=float)


def moment_arm(origin, insertion, q):
    """Moment arm ``-d(length)/dq`` in metres.

    Positive when the muscle's pull flexes the hip (raises ``q``), so a force
    ``F`` applies the hip torque ``F * moment_arm``.

    Parameters
    ----------
    origin, insertion : (float, float)
        As for :func:`path_length`.
    q : float or array_like
        Hip angle in radians.

    Returns
    -------
    float or ndarray
        The moment arm, shaped like ``q``.
    """
    return -_path(origin, insertion, q)[1]


class _Muscle:
    """One muscle on one leg: its path and the law that gives its force."""

    __slots__ = ("index", "law", "leg", "name", "offset", "path")

    def __init__(self, name, leg, index, path, law, offset):
        self.name, self.leg, self.index = name, leg, index
        self.path, self.law, self.offset = path, law, offset


class OracleHipModel:
    """Planar two-leg hip with agonist/antagonist muscle pairs and external muscles.

    Parameters
    ----------
    body : BodyParams, optional
        Mechanics and geometry; defaults to ``BodyParams()``.
    muscle : HillParams or EccerobotParams, optional
        Model of the four leg muscles; defaults to ``HillParams()``.
    external : HillParams, optional
        Model of the four external muscles; defaults to ``HillParams()``.

    Attributes
    ----------
    names : Channels
        The names of the model's muscles, motors and sensors and which
        muscle stretches which (:data:`reflexlite.bodies.hip.HIP`).

    Notes
    -----
    Muscle rest lengths are fixed by the posture with both legs hanging
    straight down (``q = 0``): a Hill muscle's passive rest length is
    ``rest_fraction`` times its length there; an ECCEROBOT cord carries
    ``pretension`` there with the spool at ``phi = 0``.
    """

    # The hip's channel names (a class attribute: every BodyModel has this body's names).
    names = HIP

    def __init__(self, body=None, muscle=None, external=None):
        body = BodyParams() if body is None else body
        muscle = HillParams() if muscle is None else muscle
        external = HillParams() if external is None else external
        if not isinstance(body, BodyParams):
            raise ValueError(f"body must be a BodyParams, got {type(body).__name__}")
        if not isinstance(muscle, tuple(MUSCLE_MODELS.values())):
            kinds = " or ".join(cls.__name__ for cls in MUSCLE_MODELS.values())
            raise ValueError(f"muscle must be a {kinds}, got {type(muscle).__name__}")
        if not isinstance(external, HillParams):
            raise ValueError(f"external must be a HillParams, got {type(external).__name__}")
        set_ = object.__setattr__  # immutable: the muscles below are built from these
        set_(self, "body", body)
        set_(self, "muscle", muscle)
        set_(self, "external", external)
        muscles, n_states = self._build_muscles()
        set_(self, "_muscles", muscles)
        set_(self, "n_states", n_states)

    def __setattr__(self, name, value):
        raise AttributeError(f"OracleHipModel is immutable; build a new one instead of setting {name!r}")

    def __delattr__(self, name):
        raise AttributeError(f"OracleHipModel is immutable; cannot delete {name!r}")

    def __reduce__(self):
        # rebuilt from its parameters (the muscles hold closures, which do not pickle)
        return (type(self), (self.body, self.muscle, self.external))

    # -- construction -----------------------------------------------------------------

    def _build_muscles(self):
        muscles, offset = [], 2 * len(SIDES)
        for leg_index, side in enumerate(SIDES):
            leg = self.body.leg(side)
            for m in leg.muscle_names():
                name = side + m
                origin, insertion = leg.attachments(m)
                params = self.muscle if name in HIP.leg else self.external
                law = params.bind(float(path_length(origin, insertion, 0.0)))
                path = path_law(origin, insertion)
                muscles.append(_Muscle(name, leg_index, HIP.actuators.index(name), path, law, offset))
                offset += law.n_states
        return tuple(muscles), offset

    # -- names --------------------------------------------------------------------------

    @property
    def muscle_name(self):
        """``"hill"`` or ``"eccerobot"``: the leg-muscle model."""
        return self.muscle.name

    @property
    def state_names(self):
        """Names of the ODE state components, in order."""
        names = [f"{kind}_{side}" for side in SIDES for kind in ("q", "dq")]
        for m in self._muscles:
            names += [f"{state}_{m.name}" for state in m.law.state_names]
        return tuple(names)

    def describe(self):
        """JSON-friendly summary of the model's parameters (for recording metadata)."""
        summary = {
            "muscle_model": self.muscle_name,
            "muscle": asdict(self.muscle),
            "external": asdict(self.external),
            "body": asdict(self.body),
        }
        return json.loads(json.dumps(summary))  # tuples become lists, as in a saved file

    def __repr__(self):
        return f"BodyModel(muscle={self.muscle_name!r}, n_states={self.n_states})"

    # -- dynamics -----------------------------------------------------------------------

    def _activations(self, activation, samples=None):
        # a list of 8 floats, or with samples=T also an (8, T) array (one column per sample)
        a = np.asarray(activation, dtype=float)
        if a.shape != (len(HIP.actuators),) and (samples is None or a.shape != (len(HIP.actuators), samples)):
            n = len(HIP.actuators)
            shapes = f"({n},)" + ("" if samples is None else f" or ({n}, {samples})")
            raise ValueError(
                f"activation must have shape {shapes} (one value per muscle: "
                f"{', '.join(HIP.actuators)}), got {a.shape}"
            )
        if not np.all(np.isfinite(a)):
            raise ValueError(f"activation must be finite, got {a}")
        return a.tolist() if a.ndim == 1 else list(a)

    def _resting(self):
        # the state with the legs at q = 0 at rest and every muscle's own states at rest
        y = np.zeros(self.n_states)
        for m in self._muscles:
            y[m.offset : m.offset + m.law.n_states] = m.law.initial_state()
        return y

    def rhs(self, activation):
        """Right-hand side ``f(t, y)`` for fixed activations of all eight muscles.

        Ordinary Python over scalar locals (see the module docstring): the
        muscle kernels and paths are bound once here, for these activations;
        a call then makes one path call and one kernel call per muscle.

        Parameters
        ----------
        activation : array_like, shape (8,)
            Activations in ``HIP.actuators`` order.

        Returns
        -------
        callable
            ``f(t, y) -> list`` of state derivatives, for
            :func:`scipy.integrate.solve_ivp` and :func:`scipy.integrate.odeint`.
        """
        a = self._activations(activation)
        g = self.body.gravity
        legs = []
        for i, side in enumerate(SIDES):
            leg = self.body.leg(side)
            muscles = tuple(
                (m.path, m.law.kernel(a[m.index], m.offset)) for m in self._muscles if m.leg == i
            )
            legs.append((2 * i, 2 * i + 1, g * leg.gravity_stiffness_per_g, leg.damping,
                         1.0 / leg.hip_inertia, muscles))
        legs = tuple(legs)
        n = self.n_states
        cos, sin = math.cos, math.sin

        def f(t, y):
            y = y.tolist()
            dy = [0.0] * n
            for iq, iw, mgc, damping, inv_inertia, muscles in legs:
                q = y[iq]
                w = y[iw]
                c, s = cos(q), sin(q)
                torque = -mgc * s - damping * w
                for path, kernel in muscles:
                    length, dlength = path(c, s)
                    torque -= kernel(length, dlength * w, y, dy) * dlength
                dy[iq] = w
                dy[iw] = torque * inv_inertia
            return dy

        return f

    def channels(self, states, activation):
        """Every output channel at the given states, for one set of activations.

        Parameters
        ----------
        states : array_like, shape (n_states, T)
            States at ``T`` instants.
        activation : array_like, shape (8,) or (8, T)
            Activations in effect, for all samples or per sample (the Hill
            force depends on them directly).

        Returns
        -------
        dict of str to ndarray, shape (T,)
            ``F_X`` (N) and ``L_X`` (m) for every muscle X, and every state
            component by name (``q_R``, ``dq_R``, ...).
        """
        y = np.asarray(states, dtype=float)
        if y.ndim != 2 or y.shape[0] != self.n_states:
            raise ValueError(f"states must have shape ({self.n_states}, T), got {y.shape}")
        a = self._activations(activation, samples=y.shape[1])
        out = {}
        for m in self._muscles:
            q, w = y[2 * m.leg], y[2 * m.leg + 1]
            length, dlength = m.path(np.cos(q), np.sin(q))
            force = m.law.force(a[m.index], length, dlength * w, y, m.offset)
            out[f"F_{m.name}"] = force * np.ones_like(q)
            out[f"L_{m.name}"] = length
        for k, name in enumerate(self.state_names):
            out[name] = y[k]
        return out

    def mechanical_energy(self, states):
        """Kinetic plus gravitational energy of the legs plus Hill passive-spring energy, in J.

        Gravitational energy is zero with the legs hanging straight down. The
        ECCEROBOT drive train's energy is not included (it is lossy by design).

        Parameters
        ----------
        states : array_like, shape (n_states, T)
        """
        y = np.asarray(states, dtype=float)
        energy = np.zeros(y.shape[1])
        for i, side in enumerate(SIDES):
            leg = self.body.leg(side)
            q, w = y[2 * i], y[2 * i + 1]
            energy += 0.5 * leg.hip_inertia * w**2
            energy += self.body.gravity * leg.gravity_stiffness_per_g * (1.0 - np.cos(q))
        for m in self._muscles:
            q = y[2 * m.leg]
            energy += m.law.elastic_energy(m.path(np.cos(q), np.sin(q))[0])
        return energy

    # -- equilibria ---------------------------------------------------------------------

    def static_torque(self, side, q, activation):
        """Net hip torque (N m) on leg ``side`` held still at angle ``q``.

        Actuator states (ECCEROBOT spools) are taken at rest, ``phi = 0``.

        Parameters
        ----------
        side : {"R", "L"}
            The leg.
        q : float
            Hip angle in rad.
        activation : array_like, shape (8,)
            Activations in ``HIP.actuators`` order.

        Returns
        -------
        float
        """
        i = SIDES.index(side) if side in SIDES else None
        if i is None:
            raise ValueError(f"side must be 'R' or 'L', got {side!r}")
        a = self._activations(activation)
        leg = self.body.leg(side)
        y = self._resting()
        c, s_ = math.cos(q), math.sin(q)
        torque = -self.body.gravity * leg.gravity_stiffness_per_g * s_
        for m in self._muscles:
            if m.leg == i:
                length, dlength = m.path(c, s_)
                torque -= m.law.force(a[m.index], length, 0.0, y, m.offset) * dlength
        return float(torque)

    def equilibrium(self, activation=None, *, bracket=1.5):
        """Static state under constant activations, found by root finding.

        Solves ``static_torque(side, q) = 0`` for each leg with Brent's method
        on ``[-bracket, bracket]`` rad; actuator states at rest.

        Parameters
        ----------
        activation : array_like, shape (8,), optional
            Defaults to all muscles relaxed: the legs hanging under gravity.
        bracket : float
            Half-width of the search interval in rad.

        Returns
        -------
        ndarray, shape (n_states,)
        """
        a = np.zeros(len(HIP.actuators)) if activation is None else activation
        y = self._resting()
        for i, side in enumerate(SIDES):
            lo, hi = self.static_torque(side, -bracket, a), self.static_torque(side, bracket, a)
            if lo * hi > 0:
                raise ValueError(
                    f"activation: no equilibrium of leg {side} within +-{bracket} rad "
                    f"(torques {lo:.3g} and {hi:.3g} N m at the ends)"
                )
            y[2 * i] = brentq(lambda q: self.static_torque(side, q, a), -bracket, bracket, xtol=1e-14)
        return y

    def rest_state(self):
        """All muscles relaxed and the legs at rest under gravity."""
        return self.equilibrium()
