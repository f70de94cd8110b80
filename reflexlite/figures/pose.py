"""What a body looks like at one instant: the small description the animation draws.

The animation (:mod:`reflexlite.figures.animation`) asks a *layout* for the
pose of each limb at the recorded joint angles and draws what it gets: a
chain of rigid segments through the hinges, and every muscle as a polyline
through its attachment (and via) points, all in world coordinates.
:class:`BodyLayout` is the layout of any :class:`~reflexlite.bodies.planar.PlanarBody`
(the thesis's hip, the six-muscle leg), drawn from the body itself:

``limbs``
    Tuple of limb keys, one drawing panel each (``("R", "L")``).
``label(limb)``
    Panel title.
``angle_channels(limb)``
    Recording channels holding the limb's joint angles in radians, in the
    order ``pose`` takes them (the hip: ``("q_R",)``; the leg:
    ``("q_Rhip", "q_Rknee")``).
``muscles(limb)``
    Names of the limb's muscles; the recording's channels ``M_<name>`` and
    ``F_<name>`` (where present) give each one's activation and force.
``colour(muscle)``
    A matplotlib colour for the muscle (:data:`MUSCLE_COLOURS`).
``pose(limb, angles)``
    A :class:`LimbPose` at those joint angles.
``recover_angles(recording)``
    The joint-angle channels computed from the muscle lengths, for
    recordings that lack them.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..bodies import PELVIS, BodyParams, PlanarBody, make_body
from ..bodies.paths import moment_arms, path_length, point_positions

#: Colours of the muscles by code: the hip's as in Figure 4; on the leg flexors warm, extensors
#: cool, the two-joint muscles darker; external muscles orange and green.
MUSCLE_COLOURS = {"Q": "firebrick", "B": "navy", "HF": "firebrick", "HE": "navy", "KE": "royalblue",
                  "KF": "salmon", "RF": "darkred", "HAM": "midnightblue", "E1": "darkorange",
                  "E2": "seagreen", "E3": "orange", "E4": "mediumseagreen"}

#: Largest length mismatch (m) :meth:`BodyLayout.recover_angles` accepts: more means the recording
#: was not made with this body's geometry.
RECOVERY_TOLERANCE = 1e-6


@dataclass(frozen=True)
class LimbPose:
    """One limb at one instant, in world coordinates (metres, ``x`` forward, ``y`` up).

    Attributes
    ----------
    chain : ndarray, shape (k + 1, 2)
        The rigid segments as one polyline: the base hinge first, then each
        further hinge, the free end last.
    hinges : ndarray, shape (k, 2)
        Positions of the hinges (the first ``k`` points of ``chain``).
    muscles : dict of str to ndarray, shape (n, 2)
        Path of every muscle, origin first, insertion last.
    ground : ndarray, shape (g, 2)
        Fixed structure drawn as a thick line (the pelvis).
    """

    chain: np.ndarray
    hinges: np.ndarray
    muscles: dict
    ground: np.ndarray

    def points(self):
        """Every point of the pose (for axis limits).

        Returns
        -------
        ndarray, shape (N, 2)
            The chain, ground and muscle points stacked.
        """
        return np.vstack([self.chain, self.ground, *self.muscles.values()])


class BodyLayout:
    """The layout of a :class:`~reflexlite.bodies.planar.PlanarBody`, one panel per limb.

    Parameters
    ----------
    body : str, BodyParams or PlanarBody
        The body drawn, as :func:`~reflexlite.bodies.make_body` takes it (a
        ``BodyParams``: the thesis's hip with those mechanics).

    Raises
    ------
    ValueError
        If ``body`` is none of these.
    """

    def __init__(self, body):
        self.body = make_body(body)
        self.limbs = tuple(self.body.sides)

    @classmethod
    def from_metadata(cls, metadata):
        """The layout of the body a simulated recording's metadata describes, or None.

        Reads ``metadata["model"]["planar_body"]`` (what
        :meth:`~reflexlite.model.body_model.BodyModel.describe` writes) or, in a recording
        of the hip without it, the hip's parameters ``metadata["model"]["body"]``.

        Parameters
        ----------
        metadata : dict
            A recording's metadata.

        Returns
        -------
        BodyLayout or None
            ``None`` when the metadata holds no body.

        Raises
        ------
        ValueError
            If the body described there is malformed.
        """
        model = (metadata.get("model") or {}) if isinstance(metadata, dict) else {}
        model = model if isinstance(model, dict) else {}
        planar, hip = model.get("planar_body"), model.get("body")
        if isinstance(planar, dict):
            return cls(PlanarBody.from_dict(planar))
        if isinstance(hip, dict):
            return cls(BodyParams.from_dict(hip))
        return None

    def _limb(self, limb):
        if limb not in self.limbs:
            raise ValueError(f"limb must be one of {', '.join(self.limbs)}, got {limb!r}")
        return self.body.limb(limb)

    def label(self, limb):
        """``"right leg"``, ``"left leg"``, or the side's name.

        Parameters
        ----------
        limb : str
            A side of the body (``"R"``).

        Returns
        -------
        str
        """
        self._limb(limb)
        return {"R": "right leg", "L": "left leg"}.get(limb, limb)

    def angle_channels(self, limb):
        """The limb's joint-angle channels (``q_R`` on the hip, ``q_Rhip``, ``q_Rknee`` on the leg).

        Parameters
        ----------
        limb : str
            A side of the body (``"R"``).

        Returns
        -------
        tuple of str
        """
        return self._limb(limb).joint_channels(limb)[0]

    def muscles(self, limb):
        """The limb's muscles then external muscles, side first (``RQ``, ..., ``RE2``).

        Parameters
        ----------
        limb : str
            A side of the body (``"R"``).

        Returns
        -------
        tuple of str
        """
        return tuple(limb + m for m in self._limb(limb).all_names)

    @staticmethod
    def colour(muscle):
        """The colour of a muscle (:data:`MUSCLE_COLOURS` by its code; grey if unknown).

        Parameters
        ----------
        muscle : str
            Side and code (``"RQ"``, ``"LHF"``).

        Returns
        -------
        str
        """
        return MUSCLE_COLOURS.get(muscle[1:], "0.3")

    def pose(self, limb, angles):
        """The limb at joint angles ``angles`` (rad).

        Parameters
        ----------
        limb : str
            A side of the body.
        angles : sequence of float
            One angle per joint of the limb.

        Returns
        -------
        LimbPose
        """
        lb = self._limb(limb)
        q = np.asarray(angles, dtype=float)
        if q.shape != (lb.chain.n_joints,):
            raise ValueError(f"angles must hold {lb.chain.n_joints} joint angles, got {q.shape}")
        chain = lb.chain.joint_positions(q)
        muscles = {limb + m: point_positions(lb.path(m), lb.chain, q) for m in lb.all_names}
        pelvic = [p for m in lb.muscle_names for f, p in lb.path(m).points if f == PELVIS]
        top = max([y for _, y in pelvic] + [0.05])
        half = 1.5 * max([abs(x) for x, _ in pelvic] + [0.05])
        return LimbPose(chain=np.asarray(chain, dtype=float), hinges=np.asarray(chain[:-1], dtype=float),
                        muscles=muscles, ground=np.array([(-half, top), (half, top)], dtype=float))

    def recover_angles(self, recording):
        """Joint angles from the leg-muscle lengths, for the limbs whose angle channels are missing.

        Per sample, Gauss-Newton on ``sum_m (l_m(q) - L_m)^2`` from the
        hanging posture, with the paths' own lengths and moment arms
        (:func:`~reflexlite.bodies.paths.path_length`): exact for the hip,
        whose two straight muscles fix its one angle, and for any limb with
        at least as many muscles as joints. Valid only for recordings made
        with this body's geometry; a mismatch above
        :data:`RECOVERY_TOLERANCE` is refused.

        Parameters
        ----------
        recording : Recording
            With the length channels ``L_<muscle>`` of every limb lacking its angles.

        Returns
        -------
        dict of str to ndarray
            The recovered angle channels (``{"q_R": ..., "q_L": ...}`` on the hip).

        Raises
        ------
        ValueError
            If a length channel needed is missing, or the lengths fit no posture of this body.
        """
        out = {}
        for side in self.limbs:
            limb = self.body.limb(side)
            wanted = limb.joint_channels(side)[0]
            if all(c in recording.sensor_names for c in wanted):
                continue
            need = [f"L_{side}{m}" for m in limb.muscle_names]
            missing = [n for n in need if n not in recording.sensor_names]
            if missing:
                raise ValueError(f"cannot recover {', '.join(wanted)}: "
                                 f"the recording lacks {', '.join(missing)}")
            target = np.array([recording.channel(n) for n in need])
            q = _solve_posture(limb, target)
            out.update(zip(wanted, q))
        return out


def _solve_posture(limb, target, iterations=50):
    # Gauss-Newton per sample (vectorised): l(q) ~ l(q0) - R (q - q0), R the moment arms
    paths, chain = [limb.path(m) for m in limb.muscle_names], limb.chain
    q = np.zeros((chain.n_joints, target.shape[1]))
    for _ in range(iterations):
        residual = np.array([path_length(p, chain, q) for p in paths]) - target
        grad = -np.array([moment_arms(p, chain, q) for p in paths])  # dl/dq: (m, n, T)
        normal = np.einsum("mnt,mkt->tnk", grad, grad)
        step = np.linalg.solve(normal, -np.einsum("mnt,mt->tn", grad, residual)[..., None])[..., 0].T
        q = q + step
        if np.max(np.abs(step)) < 1e-13:
            break
    residual = np.array([path_length(p, chain, q) for p in paths]) - target
    worst = float(np.max(np.abs(residual)))
    if not worst <= RECOVERY_TOLERANCE:
        raise ValueError(f"the muscle lengths fit no posture of this body (off by {worst:.3g} m): "
                         "the recording was made with another geometry")
    return q
