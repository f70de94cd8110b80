"""A chain's energies and statics: kinetic and potential energy, torques at rest, the hanging posture.

The formulas are those derived in :mod:`reflexlite.bodies.chain`;
:class:`~reflexlite.bodies.chain.Chain` inherits these methods from
:class:`ChainEnergy`.
"""

from __future__ import annotations

import numpy as np
from scipy.optimize import root


class ChainEnergy:
    """The energy and statics methods of :class:`~reflexlite.bodies.chain.Chain` (a mixin).

    They read the chain's ``joints``, ``n_joints``, ``lengths``, ``first_moments``,
    and its ``_q`` (shape check) and ``_moments`` (first moments and
    diagonal inertias), all defined by :class:`~reflexlite.bodies.chain.Chain`.
    """

    def kinetic_energy(self, q, dq):
        """Kinetic energy ``dtheta^T H dtheta / 2`` in J.

        Parameters
        ----------
        q, dq : array_like, shape (n,) or (n, T)
            Joint angles (rad) and speeds (rad/s).

        Returns
        -------
        float or ndarray, shape (T,)
            The kinetic energy in J.
        """
        theta = np.cumsum(self._q(q), axis=0)
        w = np.cumsum(self._q(dq), axis=0)
        first, diag = self._moments()
        L = self.lengths
        energy = 0.5 * sum(h * w[k] ** 2 for k, h in enumerate(diag))
        for i in range(self.n_joints):
            for k in range(i + 1, self.n_joints):
                energy = energy + L[i] * first[k] * np.cos(theta[i] - theta[k]) * w[i] * w[k]
        return energy

    def potential_energy(self, q, gravity):
        """Gravitational (zero hanging straight down), spring and limit energy in J.

        Parameters
        ----------
        q : array_like, shape (n,) or (n, T)
            Joint angles (rad).
        gravity : float
            Gravitational acceleration in m/s^2.

        Returns
        -------
        float or ndarray, shape (T,)
            The potential energy in J.
        """
        q = self._q(q)
        theta = np.cumsum(q, axis=0)
        first = self.first_moments
        energy = sum(gravity * s * (1.0 - np.cos(theta[k])) for k, s in enumerate(first))
        return energy + sum(j.potential_energy(q[k]) for k, j in enumerate(self.joints))

    def static_torques(self, q, gravity):
        """Joint torques of gravity, springs and limits (no motion: no damping).

        Parameters
        ----------
        q : array_like, shape (n,) or (n, T)
            Joint angles (rad).
        gravity : float
            Gravitational acceleration in m/s^2.

        Returns
        -------
        ndarray, shape (n,) or (n, T)
            The torque at each joint in N m.
        """
        q = self._q(q)
        theta = np.cumsum(q, axis=0)
        first = self.first_moments
        grav = [-gravity * s * np.sin(theta[k]) for k, s in enumerate(first)]
        # joint k carries the gravity torque of every segment beyond it
        out = [sum(grav[k:]) for k in range(self.n_joints)]
        return np.array([t + j.torque_law()(q[k], 0.0) for k, (t, j) in enumerate(zip(out, self.joints))])

    def hanging_posture(self, gravity):
        """Joint angles at which the bare chain (no muscles) hangs at rest.

        Gravity against the joint springs: all zero unless a joint spring is
        relaxed away from zero. Found by root finding from the straight posture.

        Parameters
        ----------
        gravity : float
            Gravitational acceleration in m/s^2.

        Returns
        -------
        ndarray, shape (n,)
            The hanging joint angles (rad).

        Raises
        ------
        ValueError
            If the root finding fails.
        """
        def torque(q):
            return self.static_torques(q, gravity)

        def jac(q, h=1e-6):  # an absolute step: hybr's relative one vanishes at q = 0
            return np.column_stack([(torque(q + h * e) - torque(q - h * e)) / (2 * h)
                                    for e in np.eye(len(q))])

        sol = root(torque, np.zeros(self.n_joints), jac=jac, method="hybr", tol=1e-12)
        # judged by the residual: near machine precision hybr may report slow progress
        if np.max(np.abs(torque(sol.x))) > 1e-10:
            raise ValueError(f"no hanging posture found for the chain: {sol.message}")
        return sol.x
