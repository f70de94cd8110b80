"""The hip model: a body and its muscles, as one object with a state and a right-hand side.

:class:`HipModel` joins a :class:`~reflexlite.body.BodyParams` with a muscle
model for the four leg muscles (Hill or ECCEROBOT) and one for the four
external muscles (always Hill: they stand for the environment, not the
robot). It knows the layout of the ODE state, builds the right-hand side for
a fixed set of activations, and turns states into sensor channels.
Simulating is a separate function, :func:`reflexlite.simulate`.

State layout: ``[q_R, dq_R, q_L, dq_L]`` followed by the internal states of
any leg muscle that has them (``phi_X, w_X`` for an ECCEROBOT actuator X).
"""

from __future__ import annotations

import json
import math
from dataclasses import asdict

import numpy as np
from scipy.optimize import brentq

from .body import SIDES, BodyParams, _path, path_length
from .muscles import EccerobotMuscle, EccerobotParams, HillMuscle, HillParams
from .schedule import ACTUATORS, LEG_ACTUATORS

#: Sensor channels of the thesis: forces (N) then lengths (m) of the leg muscles.
SENSOR_NAMES = tuple(f"F_{m}" for m in LEG_ACTUATORS) + tuple(f"L_{m}" for m in LEG_ACTUATORS)
#: Motor channels of the thesis: the leg muscles' commands.
MOTOR_NAMES = tuple(f"M_{m}" for m in LEG_ACTUATORS)


class _Slot:
    """One muscle on one leg: where its path runs and which law gives its force."""

    __slots__ = ("name", "leg", "index", "ox", "oy", "u", "v", "law", "offset")

    def __init__(self, name, leg, index, origin, insertion, law, offset):
        self.name, self.leg, self.index = name, leg, index
        (self.ox, self.oy), (self.u, self.v) = origin, insertion
        self.law, self.offset = law, offset


class HipModel:
    """Planar two-leg hip with agonist/antagonist muscle pairs and external muscles.

    Parameters
    ----------
    body : BodyParams, optional
        Mechanics and geometry; defaults to ``BodyParams()``.
    muscle : HillParams or EccerobotParams, optional
        Model of the four leg muscles; defaults to ``HillParams()``.
    external : HillParams, optional
        Model of the four external muscles; defaults to ``HillParams()``.

    Notes
    -----
    Muscle rest lengths are fixed by the posture with both legs hanging
    straight down (``q = 0``): a Hill muscle's passive rest length is
    ``rest_fraction`` times its length there; an ECCEROBOT cord carries
    ``pretension`` there with the spool at ``phi = 0``.
    """

    def __init__(self, body=None, muscle=None, external=None):
        self.body = BodyParams() if body is None else body
        self.muscle = HillParams() if muscle is None else muscle
        self.external = HillParams() if external is None else external
        if not isinstance(self.body, BodyParams):
            raise ValueError(f"body must be a BodyParams, got {type(self.body).__name__}")
        if not isinstance(self.muscle, (HillParams, EccerobotParams)):
            raise ValueError(
                f"muscle must be a HillParams or EccerobotParams, got {type(self.muscle).__name__}"
            )
        if not isinstance(self.external, HillParams):
            raise ValueError(f"external must be a HillParams, got {type(self.external).__name__}")
        self._slots, self.n_states = self._build_slots()

    # -- construction -----------------------------------------------------------------

    def _law(self, params, hanging_length):
        if isinstance(params, HillParams):
            return HillMuscle(params, params.rest_fraction * hanging_length)
        return EccerobotMuscle(params, hanging_length - params.pretension / params.K)

    def _build_slots(self):
        slots, offset = [], 4
        for leg_index, side in enumerate(SIDES):
            leg = self.body.leg(side)
            for m in leg.muscle_names():
                name = side + m
                origin, insertion = leg.attachments(m)
                params = self.muscle if name in LEG_ACTUATORS else self.external
                law = self._law(params, float(path_length(origin, insertion, 0.0)))
                slots.append(_Slot(name, leg_index, ACTUATORS.index(name), origin, insertion, law, offset))
                offset += law.n_states
        return tuple(slots), offset

    # -- names --------------------------------------------------------------------------

    @property
    def muscle_name(self):
        """``"hill"`` or ``"eccerobot"``: the leg-muscle model."""
        return self.muscle.name

    @property
    def state_names(self):
        """Names of the ODE state components, in order."""
        names = ["q_R", "dq_R", "q_L", "dq_L"]
        for s in self._slots:
            if s.law.n_states:
                names += [f"phi_{s.name}", f"w_{s.name}"]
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
        return f"HipModel(muscle={self.muscle_name!r}, n_states={self.n_states})"

    def __getstate__(self):
        # the generated right-hand sides (see _compile_rhs) do not pickle; they are rebuilt on use
        state = self.__dict__.copy()
        state.pop("_rhs_cache", None)
        return state

    # -- dynamics -----------------------------------------------------------------------

    def _activations(self, activation):
        a = np.asarray(activation, dtype=float)
        if a.shape != (len(ACTUATORS),):
            raise ValueError(
                f"activation must have shape ({len(ACTUATORS)},) (one value per muscle: "
                f"{', '.join(ACTUATORS)}), got {a.shape}"
            )
        if not np.all(np.isfinite(a)):
            raise ValueError(f"activation must be finite, got {a}")
        return a.tolist()

    def rhs(self, activation):
        """Right-hand side ``f(t, y)`` for fixed activations of all eight muscles.

        Written with scalar arithmetic on Python floats: with a dozen states,
        that is several times faster than small-array NumPy. The function is
        generated for this model and these activations (every muscle law
        inlined, every parameter a constant, the contractile term of relaxed
        Hill muscles left out: it is exactly 0), with the same floating-point
        operations in the same order as the muscle laws in
        :mod:`reflexlite.muscles`, so it returns the same numbers as
        :meth:`rhs_reference`, the plain loop over the laws.

        Parameters
        ----------
        activation : array_like, shape (8,)
            Activations in :data:`~reflexlite.schedule.ACTUATORS` order.

        Returns
        -------
        callable
            ``f(t, y) -> list`` of state derivatives, for :func:`scipy.integrate.solve_ivp`.
        """
        a = self._activations(activation)
        return _compile_rhs(self, a)

    def rhs_reference(self, activation):
        """The right-hand side as a plain loop over the muscle laws (slow; for tests).

        Same signature and result as :meth:`rhs`.
        """
        a = self._activations(activation)
        g = self.body.gravity
        legs = []
        for side in SIDES:
            leg = self.body.leg(side)
            legs.append((g * leg.gravity_stiffness_per_g, leg.damping, 1.0 / leg.hip_inertia))
        plan = [
            [(s.ox, s.oy, s.u, s.v, s.law, s.offset, a[s.index]) for s in self._slots if s.leg == i]
            for i in range(2)
        ]
        n = self.n_states
        cos, sin = math.cos, math.sin

        def f(t, y):
            y = y.tolist()
            dy = [0.0] * n
            for i in (0, 1):
                q, w = y[2 * i], y[2 * i + 1]
                c, s = cos(q), sin(q)
                mgc, damping, inv_inertia = legs[i]
                torque = -mgc * s - damping * w
                for ox, oy, u, v, law, offset, act in plan[i]:
                    length, dlength = _path(ox, oy, u, v, c, s)
                    force = law.force(act, length, dlength * w, y, offset)
                    torque -= force * dlength
                    law.derivatives(act, force, y, offset, dy)
                dy[2 * i] = w
                dy[2 * i + 1] = torque * inv_inertia
            return dy

        return f

    def channels(self, states, activation):
        """Every output channel at the given states, for one set of activations.

        Parameters
        ----------
        states : array_like, shape (n_states, T)
            States at ``T`` instants.
        activation : array_like, shape (8,)
            Activations in effect (the Hill force depends on them directly).

        Returns
        -------
        dict of str to ndarray, shape (T,)
            ``F_X`` (N) and ``L_X`` (m) for every muscle X, and every state
            component by name (``q_R``, ``dq_R``, ...).
        """
        y = np.asarray(states, dtype=float)
        if y.ndim != 2 or y.shape[0] != self.n_states:
            raise ValueError(f"states must have shape ({self.n_states}, T), got {y.shape}")
        a = self._activations(activation)
        out = {}
        for s in self._slots:
            q, w = y[2 * s.leg], y[2 * s.leg + 1]
            length, dlength = _path(s.ox, s.oy, s.u, s.v, np.cos(q), np.sin(q))
            force = s.law.force(a[s.index], length, dlength * w, y, s.offset)
            out[f"F_{s.name}"] = force * np.ones_like(q)
            out[f"L_{s.name}"] = length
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
        for s in self._slots:
            q = y[2 * s.leg]
            length = _path(s.ox, s.oy, s.u, s.v, np.cos(q), np.sin(q))[0]
            energy += s.law.elastic_energy(length)
        return energy

    # -- equilibria ---------------------------------------------------------------------

    def static_torque(self, side, q, activation):
        """Net hip torque (N m) on leg ``side`` held still at angle ``q``.

        Actuator states (ECCEROBOT spools) are taken at rest, ``phi = 0``.
        """
        i = SIDES.index(side) if side in SIDES else None
        if i is None:
            raise ValueError(f"side must be 'R' or 'L', got {side!r}")
        a = self._activations(activation)
        leg = self.body.leg(side)
        y = np.zeros(self.n_states)
        c, s_ = math.cos(q), math.sin(q)
        torque = -self.body.gravity * leg.gravity_stiffness_per_g * s_
        for s in self._slots:
            if s.leg == i:
                length, dlength = _path(s.ox, s.oy, s.u, s.v, c, s_)
                torque -= s.law.force(a[s.index], length, 0.0, y, s.offset) * dlength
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
        a = np.zeros(len(ACTUATORS)) if activation is None else activation
        y = np.zeros(self.n_states)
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


# -- the generated right-hand side --------------------------------------------------------
#
# HipModel.rhs returns a function generated for the model: one straight-line
# Python function per pattern of active Hill muscles, with every parameter a
# literal and every muscle law inlined. The profile of the plain loop
# (rhs_reference) showed 70% of the simulator's time in the right-hand side,
# most of it in calls (_path, force, hill_force, contractile_force, _relu);
# the generated function makes none. Every expression keeps the operation
# order of the law it inlines (body._path, muscles.hill.hill_force,
# muscles.eccerobot.cord_force / spool_acceleration), so its results equal
# the reference's.


def _lit(x):
    """A float as a source literal that reads back exactly."""
    return f"({float(x)!r})"


def _hill_lines(k, slot, active, out):
    p, l0 = slot.law.params, slot.law.rest_length
    pe = f"{_lit(p.k_pe)} * (L{k} - {_lit(l0)})"
    if not active:  # F_CE = 0 / (...) = 0 exactly, and 0.0 + F_PE == F_PE
        out.append(f"F{k} = {pe}")
    elif p.force_velocity == "quadratic":
        out.append(f"sp{k} = dL{k} * w")
        out.append(f"F{k} = ag{k} / (1.0 + {_lit(p.damping)} * sp{k} * sp{k}) + {pe}")
    else:
        floor = 1.0 / p.eccentric_max
        out.append(f"sp{k} = dL{k} * w")
        out.append(f"d{k} = 1.0 - {_lit(p.damping)} * sp{k} - {_lit(floor)}")
        out.append(f"F{k} = ag{k} / ({_lit(floor)} + (d{k} if d{k} > 0.0 else 0.0)) + {pe}")
    out.append(f"if not F{k} > 0.0: F{k} = 0.0")


def _ecc_lines(k, slot, out, derivs):
    p, o = slot.law.params, slot.offset
    driven = 1.0 / p.eta if p.driven_efficiency is None else p.driven_efficiency
    out += [
        f"st{k} = L{k} - {_lit(slot.law.free_length)} + {_lit(p.r)} * y{o}",
        f"fc{k} = {_lit(p.K)} * st{k} + {_lit(p.D)} * (dL{k} * w + {_lit(p.r)} * y{o + 1})",
        f"F{k} = fc{k} if (fc{k} > 0.0 and st{k} > 0.0) else 0.0",
        f"sg{k} = y{o + 1} / (y{o + 1} * y{o + 1} + {_lit(p.friction_smoothing * p.friction_smoothing)}) ** 0.5",
        f"mt{k} = kti{k} - {_lit(p.mu_M * p.N)} * y{o + 1} - {_lit(p.tau_CM)} * sg{k}",
        f"pw{k} = mt{k} * {_lit(p.N)} * y{o + 1}",
        f"dr{k} = 0.5 + 0.5 * (pw{k} / (pw{k} * pw{k} + {_lit(p.power_smoothing * p.power_smoothing)}) ** 0.5)",
        f"ef{k} = dr{k} * {_lit(p.eta)} + (1.0 - dr{k}) * {_lit(driven)}",
        f"ac{k} = ({_lit(p.N)} * ef{k} * mt{k} - {_lit(p.mu_G)} * y{o + 1} - {_lit(p.tau_CG)} * sg{k} "
        f"- {_lit(p.r)} * F{k}) / ({_lit(p.J_G)} + ef{k} * {_lit(p.N)} * {_lit(p.N)} * {_lit(p.J_M)})",
    ]
    derivs[o], derivs[o + 1] = f"y{o + 1}", f"ac{k}"


def _rhs_source(model, active):
    """Source of ``make(a) -> f(t, y)`` for one pattern of active Hill muscles."""
    g = model.body.gravity
    derivs = {}
    make = ["def make(a):"]
    body = []
    for k, s in enumerate(model._slots):
        if isinstance(s.law, HillMuscle):
            if active[k]:
                make.append(f"    ag{k} = {_lit(s.law.params.force_gain)} * (0.5 * (a[{s.index}] + abs(a[{s.index}])))")
        else:
            p = s.law.params
            make.append(f"    kti{k} = {_lit(p.K_T)} * ({_lit(p.amps_per_activation)} * a[{s.index}])")
    for i, side in enumerate(SIDES):
        leg = model.body.leg(side)
        mgc, damping, inv_inertia = g * leg.gravity_stiffness_per_g, leg.damping, 1.0 / leg.hip_inertia
        lines = [f"q = y{2 * i}", f"w = y{2 * i + 1}", "c = cos(q)", "s = sin(q)",
                 f"torque = {_lit(-mgc)} * s - {_lit(damping)} * w"]
        for k, s in enumerate(model._slots):
            if s.leg != i:
                continue
            ox, oy, u, v = (_lit(x) for x in (s.ox, s.oy, s.u, s.v))
            lines += [
                f"ex = {u} * c + {v} * s - {ox}",
                f"ey = {u} * s - {v} * c - {oy}",
                f"L{k} = (ex * ex + ey * ey) ** 0.5",
                f"dL{k} = (ex * ({v} * c - {u} * s) + ey * ({u} * c + {v} * s)) / L{k}",
            ]
            if isinstance(s.law, HillMuscle):
                _hill_lines(k, s, active[k], lines)
            else:
                _ecc_lines(k, s, lines, derivs)
            lines.append(f"torque -= F{k} * dL{k}")
        lines.append(f"dw{i} = torque * {_lit(inv_inertia)}")
        derivs[2 * i], derivs[2 * i + 1] = f"y{2 * i + 1}", f"dw{i}"
        body += lines
    order = range(model.n_states)
    unpack = ", ".join(f"y{j}" for j in order)
    src = make + ["    def f(t, y):", f"        {unpack}, = y.tolist()"]
    src += ["        " + line for line in body]
    src += [f"        return [{', '.join(derivs[j] for j in order)}]", "    return f"]
    return "\n".join(src) + "\n"


def _compile_rhs(model, a):
    """The generated right-hand side of ``model`` for activations ``a`` (a list of 8 floats)."""
    active = tuple(
        isinstance(s.law, HillMuscle)
        and s.law.params.force_gain * (0.5 * (a[s.index] + abs(a[s.index]))) != 0.0
        for s in model._slots
    )
    cache = model.__dict__.setdefault("_rhs_cache", {})
    key = active
    make = cache.get(key)
    if make is None:
        namespace = {"cos": math.cos, "sin": math.sin}
        exec(compile(_rhs_source(model, active), f"<reflexlite rhs {key}>", "exec"), namespace)
        make = cache[key] = namespace["make"]
    return make(a)
