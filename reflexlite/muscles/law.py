"""What a muscle model provides: a parameter record and the law it binds to one path.

A muscle model is a parameter record registered in
:data:`reflexlite.muscles.MUSCLE_MODELS` whose ``bind(hanging_length)``
returns a :class:`MuscleLaw`: the law of one muscle on one path (the record
decides the rest length from the path's length at the limb's hanging
posture, :meth:`~reflexlite.bodies.limb.Limb.hanging_lengths`). The model
(:class:`~reflexlite.model.body_model.BodyModel`) and the body's ODE
(:mod:`reflexlite.model.ode`) call nothing else, so a new muscle model is a
record and a :class:`MuscleLaw` subclass; the state layout, the sensors and
the integrators follow from its ``state_names``.

A muscle with first-order activation dynamics, for example, declares
``state_names = ("act",)`` and its kernel writes ``dy[offset] = (u - act) /
tau`` (``tests/test_muscles_law.py`` plugs in such a muscle).
"""

from __future__ import annotations


class MuscleLaw:
    """A muscle law bound to one path: the protocol the model calls.

    Subclasses define :meth:`kernel` and :meth:`force`, and ``state_names``
    if the law has ODE states of its own; the other methods have defaults.

    Attributes
    ----------
    state_names : tuple of str
        Names of the law's own ODE states (``()`` for none; the model appends
        them to the state as ``{name}_{muscle}``, e.g. ``phi_RQ``).
    """

    state_names = ()

    @property
    def n_states(self):  # property: numpydoc ignore=RT01
        """Number of the law's own ODE states (``len(state_names)``)."""
        return len(self.state_names)

    def initial_state(self):
        """The law's own states at rest (default all 0).

        Returns
        -------
        tuple of float
            One value per name of ``state_names``.
        """
        return (0.0,) * self.n_states

    def held_state(self, activation):
        """The law's own states when held still under a constant activation (default: at rest).

        Used by :meth:`~reflexlite.model.body_model.BodyModel.static_torque` and
        :meth:`~reflexlite.model.body_model.BodyModel.equilibrium`; a law whose
        activation is a state returns it.

        Parameters
        ----------
        activation : float
            The activation held.

        Returns
        -------
        tuple of float
            One value per name of ``state_names``.
        """
        return self.initial_state()

    def kernel(self, activation, offset):
        """The law at a fixed activation, for the right-hand side.

        Parameters
        ----------
        activation : float
            The activation (motor command) in effect.
        offset : int
            Index of the law's first own state in the state ``y``.

        Returns
        -------
        callable
            ``k(length, speed, y, dy) -> force``: the tension (N) from the
            path length (m), its lengthening speed (m/s) and the law's states
            ``y[offset:offset + n_states]``, writing their derivatives into
            ``dy[offset:offset + n_states]`` (``y`` and ``dy`` are Python
            lists of floats).
        """
        raise NotImplementedError

    def force(self, activation, length, speed, y, offset):
        """The same tension as :meth:`kernel`'s on arrays of samples (for the sensors).

        Parameters
        ----------
        activation : float or ndarray
            The activation in effect (per sample, or one for all).
        length : float or ndarray
            Path length in m.
        speed : float or ndarray
            Lengthening speed in m/s.
        y : ndarray
            The model's states, one column per sample.
        offset : int
            Index of the law's first own state in ``y``.

        Returns
        -------
        float or ndarray
            The tension in N, shaped like ``length``.
        """
        raise NotImplementedError

    def elastic_energy(self, length):
        """Energy stored in the law's elastic elements, in J (default 0: not tracked).

        Parameters
        ----------
        length : float or ndarray
            Path length in m.

        Returns
        -------
        float or ndarray
            The energy, shaped like ``length``.
        """
        return 0.0 * length
