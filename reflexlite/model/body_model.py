"""The :class:`BodyModel`: a planar body and its muscles, with a state layout, a right-hand side and readouts.

The model binds every muscle of every limb to its law (a
:class:`~reflexlite.muscles.law.MuscleLaw` of the limb's muscle model, or of
the external muscles' Hill model), lays out the state (every limb's joint
angles and speeds, limb by limb, then every muscle's own states) and builds
the right-hand side of :mod:`reflexlite.model.ode` for a set of
activations; its sensors, static torques and equilibria are computed in its
``_readouts`` module.
"""

from __future__ import annotations

import json
from dataclasses import asdict

import numpy as np

from ..bodies import make_body
from ..bodies.hip import BodyParams
from ..bodies.paths import angle_law, path_law
from ..muscles import MUSCLE_MODELS, HillParams
from . import ode
from ._readouts import channels, equilibrium, static_stiffness, static_torque


class _Muscle:
    """One muscle of one limb: its path laws, its bound law and where its states sit."""

    __slots__ = ("angle", "column", "law", "local", "name", "offset", "path")

    def __init__(self, name, column, path, angle, law, offset, local):
        self.name, self.column, self.path, self.angle = name, column, path, angle
        self.law, self.offset, self.local = law, offset, local


class _LimbModel:
    """One limb with its muscles bound to their laws, and where its state sits in the body's."""

    __slots__ = ("kinematics", "limb", "muscles", "n_states", "side", "state")

    def __init__(self, side, limb, muscles, kinematics, state):
        self.side, self.limb, self.muscles = side, limb, muscles
        self.kinematics = kinematics  # positions of q_1..q_n, dq_1..dq_n in the body's state
        self.state = state  # positions of the limb's whole state in the body's
        self.n_states = len(state)


class BodyModel:
    """A planar body with its leg muscles and external muscles: state, right-hand side, sensors.

    Parameters
    ----------
    body : str, BodyParams or PlanarBody, optional
        The limbs, their muscle paths and gravity: a name of
        :data:`reflexlite.bodies.BODIES` (``"hip"``, ``"leg"``), the thesis's
        hip with the mechanics of a :class:`~reflexlite.bodies.hip.BodyParams`,
        or any :class:`~reflexlite.bodies.planar.PlanarBody`; default the
        thesis's hip.
    muscle : HillParams, EccerobotParams or PhysiologicalParams, optional
        Model of the limbs' own muscles (a value of
        :data:`reflexlite.muscles.MUSCLE_MODELS`); defaults to ``HillParams()``.
    external : HillParams, optional
        Model of the external muscles; defaults to ``HillParams()``.

    Attributes
    ----------
    body : PlanarBody
        The body the model simulates.
    body_params : BodyParams or None
        The hip's parameters when ``body`` was given as a ``BodyParams``
        (or by default), else None.
    muscle, external : parameter records
        As given (or the defaults).
    names : Channels
        The names of the model's muscles, motors and sensors and which muscle
        stretches which (:meth:`PlanarBody.channels`;
        :data:`~reflexlite.bodies.hip.HIP` for the hip).
    n_states : int
        Length of the state.

    Raises
    ------
    ValueError
        If ``body`` names no body or is neither a ``BodyParams`` nor a
        ``PlanarBody``, or a muscle record is of the wrong kind.

    Notes
    -----
    Muscle rest lengths are fixed by each limb's hanging posture (all joint
    angles 0 for the hip): a Hill muscle's passive rest length is
    ``rest_fraction`` times its length there; an ECCEROBOT cord carries
    ``pretension`` there with the spool at ``phi = 0``.
    """

    def __init__(self, body=None, muscle=None, external=None):
        params = BodyParams() if body is None or body == "hip" else body
        planar = make_body(params)
        muscle = HillParams() if muscle is None else muscle
        external = HillParams() if external is None else external
        if not isinstance(muscle, tuple(MUSCLE_MODELS.values())):
            kinds = " or ".join(cls.__name__ for cls in MUSCLE_MODELS.values())
            raise ValueError(f"muscle must be a {kinds}, got {type(muscle).__name__}")
        if not isinstance(external, HillParams):
            raise ValueError(f"external must be a HillParams, got {type(external).__name__}")
        set_ = object.__setattr__  # immutable: the muscles below are built from these
        set_(self, "body", planar)
        set_(self, "body_params", params if isinstance(params, BodyParams) else None)
        set_(self, "muscle", muscle)
        set_(self, "external", external)
        names = planar.channels()
        set_(self, "names", names)
        kinematic = []
        for side, limb in planar.limbs:
            qs, dqs = limb.joint_channels(side)
            kinematic += qs + dqs
        state_names, limbs, offset = list(kinematic), [], len(kinematic)
        start = 0
        for side, limb in planar.limbs:
            n = limb.chain.n_joints
            kin = tuple(range(start, start + 2 * n))
            start += 2 * n
            hanging = limb.hanging_lengths(planar.gravity)
            muscles, own, local = [], [], 2 * n
            for m in limb.all_names:
                name = side + m
                record = muscle if m in limb.muscle_names else external
                law = record.bind(hanging[m])
                path = limb.path(m)
                muscles.append(_Muscle(name, names.actuators.index(name), path_law(path, limb.chain),
                                       angle_law(path, limb.chain), law, offset, local))
                own += range(offset, offset + law.n_states)
                state_names += [f"{s}_{name}" for s in law.state_names]
                offset += law.n_states
                local += law.n_states
            limbs.append(_LimbModel(side, limb, tuple(muscles), kin, np.array(kin + tuple(own), dtype=int)))
        set_(self, "_limbs", tuple(limbs))
        set_(self, "n_states", offset)
        set_(self, "state_names", tuple(state_names))
        set_(self, "kinematic_names", tuple(kinematic))

    def __setattr__(self, name, value):
        raise AttributeError(f"{type(self).__name__} is immutable; "
                             f"build a new one instead of setting {name!r}")

    def __delattr__(self, name):
        raise AttributeError(f"{type(self).__name__} is immutable; cannot delete {name!r}")

    def __reduce__(self):
        # rebuilt from its parameters (the muscles hold closures, which do not pickle)
        return (type(self), (self.body_params or self.body, self.muscle, self.external))

    # -- names --------------------------------------------------------------------------

    @property
    def muscle_name(self):  # property: numpydoc ignore=RT01
        """The leg-muscle model's name (``"hill"``, ``"eccerobot"``, ...)."""
        return self.muscle.name

    @property
    def limb_states(self):  # property: numpydoc ignore=RT01
        """Per limb, in ``body.sides`` order: the positions (int arrays) of its state in the body's."""
        return tuple(limb.state.copy() for limb in self._limbs)

    @property
    def limb_actuators(self):  # property: numpydoc ignore=RT01
        """Per limb: the columns of ``names.actuators`` (a schedule's) that drive its muscles."""
        return tuple(tuple(m.column for m in limb.muscles) for limb in self._limbs)

    def describe(self):
        """JSON-friendly summary of the model's parameters (for recording metadata).

        Returns
        -------
        dict
            The muscle model's name, the leg- and external-muscle parameter
            records, the body's name and ``body.describe()``, with tuples
            as lists (as a saved file reads back).
        """
        summary = {
            "muscle_model": self.muscle_name,
            "muscle": asdict(self.muscle),
            "external": asdict(self.external),
            "body_name": self.body.name,
            "planar_body": self.body.describe(),
        }
        if self.body_params is not None:  # the hip's own record, as its parameters were given
            summary["body"] = asdict(self.body_params)
        return json.loads(json.dumps(summary))  # tuples become lists, as in a saved file

    def __repr__(self):
        return (f"{type(self).__name__}(body={self.body.name!r}, muscle={self.muscle_name!r}, "
                f"n_states={self.n_states})")

    # -- dynamics -----------------------------------------------------------------------

    def _activations(self, activation, samples=None):
        # a list of floats, or with samples=T also an (n, T) array (one column per sample)
        a = np.asarray(activation, dtype=float)
        n = len(self.names.actuators)
        if a.shape != (n,) and (samples is None or a.shape != (n, samples)):
            shapes = f"({n},)" + ("" if samples is None else f" or ({n}, {samples})")
            raise ValueError(
                f"activation must have shape {shapes} (one value per muscle: "
                f"{', '.join(self.names.actuators)}), got {a.shape}"
            )
        if not np.all(np.isfinite(a)):
            raise ValueError(f"activation must be finite, got {a}")
        return a.tolist() if a.ndim == 1 else list(a)

    def _resting(self):
        # the state with every joint at 0 and every muscle's own states at rest
        y = np.zeros(self.n_states)
        for limb in self._limbs:
            for m in limb.muscles:
                y[m.offset : m.offset + m.law.n_states] = m.law.initial_state()
        return y

    def _held(self, a):
        # the resting state with every muscle's own states as held under the activations a
        y = self._resting()
        for limb in self._limbs:
            for m in limb.muscles:
                y[m.offset : m.offset + m.law.n_states] = m.law.held_state(a[m.column])
        return y

    def rhs(self, activation):
        """Right-hand side ``f(t, y)`` of the whole body for fixed activations of all muscles.

        Ordinary Python over scalar locals (:mod:`reflexlite.model.ode`): the
        muscle kernels and paths are bound once here, for these activations;
        a call then makes one path call and one kernel call per muscle.

        Parameters
        ----------
        activation : array_like, shape (len(names.actuators),)
            Activations in ``names.actuators`` order (the schedule's).

        Returns
        -------
        callable
            ``f(t, y) -> list`` of state derivatives, for
            :func:`scipy.integrate.solve_ivp` and :func:`scipy.integrate.odeint`.
        """
        a = self._activations(activation)
        g = self.body.gravity
        steps = tuple(ode.limb_step(limb.limb, g, [m.law.kernel(a[m.column], m.offset) for m in limb.muscles],
                                   limb.kinematics) for limb in self._limbs)
        n = self.n_states

        def f(t, y):
            y = y.tolist()
            dy = [0.0] * n
            for step in steps:
                step(y, dy)
            return dy

        return f

    def limb_rhs(self, limb, activation, *, reuse=False):
        """Right-hand side ``f(t, y)`` of one limb alone, on its own state (:attr:`limb_states`).

        Parameters
        ----------
        limb : int
            Index of the limb, in ``body.sides`` order.
        activation : array_like, shape (len(names.actuators),)
            Activations of all muscles; the limb reads its own.
        reuse : bool
            Allow ``f`` to return one buffer it overwrites at every call, for
            an integrator that copies the result at once
            (:func:`reflexlite.model.ode.limb_rhs`).

        Returns
        -------
        callable
            ``f(t, y) -> list`` (or the reused ndarray) with ``y = state[limb_states[limb]]``.
        """
        a = self._activations(activation)
        lm = self._limbs[limb]
        kernels = [m.law.kernel(a[m.column], m.local) for m in lm.muscles]
        return ode.limb_rhs(lm.limb, self.body.gravity, kernels, lm.n_states, reuse=reuse)

    def channels(self, states, activation):
        """Every output channel at the given states, for one set of activations.

        Parameters
        ----------
        states : array_like, shape (n_states, T)
            States at ``T`` instants.
        activation : array_like, shape (n,) or (n, T)
            Activations in effect (``n = len(names.actuators)``), for all
            samples or per sample (the Hill force depends on them directly).

        Returns
        -------
        dict of str to ndarray, shape (T,)
            ``F_X`` (N) and ``L_X`` (m) for every muscle X (external muscles
            included), and every state component by name (``q_R``, ``dq_R``, ...).
        """
        return channels(self, states, activation)

    def mechanical_energy(self, states):
        """Kinetic, gravitational, joint-spring and joint-limit energy plus the muscles' elastic energy, in J.

        Elastic energy: each law's ``elastic_energy`` (Hill passive springs,
        physiological passive elements).

        Gravitational energy is zero with every limb hanging straight down.
        The ECCEROBOT drive train's energy is not included (it is lossy by design).

        Parameters
        ----------
        states : array_like, shape (n_states, T)
            States at ``T`` instants.

        Returns
        -------
        ndarray, shape (T,)
            The energy at each instant, in J.
        """
        y = np.asarray(states, dtype=float)
        energy = np.zeros(y.shape[1])
        for limb in self._limbs:
            chain, n = limb.limb.chain, limb.limb.chain.n_joints
            q, w = y[list(limb.kinematics[:n])], y[list(limb.kinematics[n:])]
            energy += chain.kinetic_energy(q, w) + chain.potential_energy(q, self.body.gravity)
            frames = chain.frames(q)
            for m in limb.muscles:
                energy += m.law.elastic_energy(m.path(frames)[0])
        return energy

    # -- equilibria ---------------------------------------------------------------------

    def _limb(self, side):
        for limb in self._limbs:
            if limb.side == side:
                return limb
        raise ValueError(f"side must be one of {', '.join(self.body.sides)}, got {side!r}")

    def relaxed_forces(self, side):
        """The tension law ``F(length, speed)`` (N) of every muscle of limb ``side``, all relaxed.

        Each muscle (its own, then the external ones, in the limb's
        ``all_names`` order) at activation 0 with its own states at rest:
        the passive stiffness and damping the linearised limb sees
        (:func:`reflexlite.expected.linear.linearize`).

        Parameters
        ----------
        side : str
            The limb (``"R"`` or ``"L"``).

        Returns
        -------
        tuple of callable
            ``force(length, speed)``: length in m, lengthening speed in m/s.
        """
        limb = self._limb(side)
        rest = self._resting()
        return tuple((lambda length, speed, law=m.law, y=rest[m.offset:m.offset + m.law.n_states]:
                      law.force(0.0, length, speed, y, 0)) for m in limb.muscles)

    def static_torque(self, side, q, activation):
        """Net joint torque (N m) on limb ``side`` held still at joint angles ``q``.

        Muscle states are those held under the activation (a physiological
        muscle's activation equals its excitation); ECCEROBOT spools are taken
        at rest, ``phi = 0``.

        Parameters
        ----------
        side : str
            The limb (``"R"`` or ``"L"``).
        q : float or sequence of float
            Joint angles in rad: a float for a one-joint limb (the hip).
        activation : array_like, shape (len(names.actuators),)

        Returns
        -------
        float (one joint) or ndarray, shape (n,)
        """
        return static_torque(self, self._limb(side), q, activation)

    def static_stiffness(self, side, q, activation=None):
        """Stiffness ``K = -d(static torque)/dq`` (N m/rad) of limb ``side`` held at ``q``.

        Central differences of :meth:`static_torque` (gravity, the joints'
        springs and limits, the muscles' tension at zero speed).

        Parameters
        ----------
        side : str
            The limb (``"R"`` or ``"L"``).
        q : float or sequence of float
            Joint angles in rad.
        activation : array_like, shape (len(names.actuators),), optional
            Defaults to all muscles relaxed.

        Returns
        -------
        ndarray, shape (n, n)
            One row and column per joint.
        """
        a = np.zeros(len(self.names.actuators)) if activation is None else activation
        return static_stiffness(self, self._limb(side), q, a)

    def equilibrium(self, activation=None, *, bracket=1.5):
        """Static state under constant activations, found by root finding.

        One-joint limbs (the hip): Brent's method on ``static_torque(side, q)
        = 0`` on ``[-bracket, bracket]`` rad. Longer chains: Newton's method
        from the hanging posture
        of the static torques. Muscle states as in
        :meth:`static_torque`.

        Parameters
        ----------
        activation : array_like, shape (len(names.actuators),), optional
            Defaults to all muscles relaxed: the limbs at rest under gravity.
        bracket : float
            Half-width of the search interval in rad (one-joint limbs).

        Returns
        -------
        ndarray, shape (n_states,)
        """
        return equilibrium(self, activation, bracket)

    def rest_state(self):
        """All muscles relaxed and the limbs at rest under gravity.

        Returns
        -------
        ndarray, shape (n_states,)
            The state of :meth:`equilibrium` with no activation.
        """
        return self.equilibrium()
