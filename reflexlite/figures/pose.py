"""What a body looks like at one instant: the small description the animation draws.

The animation (:mod:`reflexlite.figures.animation`) knows nothing about hips.
It asks a *layout* for the pose of each limb at the recorded joint angles and
draws what it gets: a chain of rigid segments through the hinges, and every
muscle as a polyline through its attachment (and via) points, all in world
coordinates. A body plugs in by providing a layout:

``limbs``
    Tuple of limb keys, one drawing panel each (the hip: ``("R", "L")``).
``label(limb)``
    Panel title.
``angle_channels(limb)``
    Recording channels holding the limb's joint angles in radians, in the
    order ``pose`` takes them (the hip: ``("q_R",)``).
``muscles(limb)``
    Names of the limb's muscles; the recording's channels ``M_<name>`` and
    ``F_<name>`` (where present) give each one's activation and force.
``colour(muscle)``
    A matplotlib colour for the muscle.
``pose(limb, angles)``
    A :class:`LimbPose` at those joint angles.
``recover_angles(recording)`` (optional)
    The joint-angle channels computed from other channels, for recordings
    that lack them; raises :class:`ValueError` when it cannot.

A planar serial-chain leg (hip, knee, two-joint muscles) is the same thing
with two angles per limb, a three-point chain and muscles whose insertion
depends on both angles.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..body import SIDES, BodyParams, LegParams, insertion_position

#: Colours of the hip's muscles, as in Figure 4.
HIP_COLOURS = {"Q": "firebrick", "B": "navy", "E1": "darkorange", "E2": "seagreen"}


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


class HipLayout:
    """The layout of :class:`~reflexlite.model.HipModel`'s two-leg hip.

    Each leg is its own panel with the hip hinge at the origin, as in
    Figure 4: one segment (the thigh) hanging from the hinge, the pelvis
    above it, and four straight muscles, the Quadriceps and Biceps from the
    pelvis and the two external muscles from their world anchors.

    Parameters
    ----------
    body : BodyParams
    """

    limbs = SIDES

    def __init__(self, body):
        if not isinstance(body, BodyParams):
            raise ValueError(f"body must be a BodyParams, got {type(body).__name__}")  # noqa: TRY004
        self.body = body

    @classmethod
    def from_metadata(cls, metadata):
        """The layout of the body stored in a simulated recording's metadata.

        Parameters
        ----------
        metadata : dict
            A recording's metadata, with the model's parameters under
            ``metadata["model"]["body"]`` (as :func:`reflexlite.simulation.simulate` writes).

        Returns
        -------
        HipLayout or None
            ``None`` when the metadata holds no body.
        """
        body = (metadata.get("model") or {}).get("body") if isinstance(metadata, dict) else None
        if not isinstance(body, dict):
            return None
        try:
            legs = {side: LegParams(**{k: tuple(v) if isinstance(v, list) else v
                                       for k, v in body[side].items()})
                    for side in ("right", "left")}
            return cls(BodyParams(right=legs["right"], left=legs["left"], gravity=body.get("gravity", 9.81)))
        except (KeyError, TypeError) as exc:
            raise ValueError(f"metadata['model']['body'] is not a BodyParams record: {exc}") from None

    def label(self, limb):
        """The leg's name, for panel titles.

        Parameters
        ----------
        limb : {"R", "L"}
            The leg.

        Returns
        -------
        str
            ``"right leg"`` or ``"left leg"``.

        Raises
        ------
        ValueError
            If ``limb`` is not ``"R"`` or ``"L"``.
        """
        return {"R": "right leg", "L": "left leg"}[self._side(limb)]

    def angle_channels(self, limb):
        """The recording channel of the leg's hip angle.

        Parameters
        ----------
        limb : {"R", "L"}
            The leg.

        Returns
        -------
        tuple of str
            ``("q_R",)`` or ``("q_L",)``: the hip angle, as
            :func:`reflexlite.simulation.simulate` records it.

        Raises
        ------
        ValueError
            If ``limb`` is not ``"R"`` or ``"L"``.
        """
        return (f"q_{self._side(limb)}",)

    def muscles(self, limb):
        """The names of the leg's muscles.

        Parameters
        ----------
        limb : {"R", "L"}
            The leg.

        Returns
        -------
        tuple of str
            ``("RQ", "RB", "RE1", "RE2")`` for the right leg, likewise for the
            left.

        Raises
        ------
        ValueError
            If ``limb`` is not ``"R"`` or ``"L"``.
        """
        side = self._side(limb)
        return tuple(side + m for m in LegParams.muscle_names())

    def colour(self, muscle):
        """The Figure 4 colour of a muscle (``"RQ"``: firebrick, ...).

        Parameters
        ----------
        muscle : str
            A muscle name with its side prefix, e.g. ``"RQ"`` or ``"LE1"``.

        Returns
        -------
        str
            A matplotlib colour; ``"0.3"`` (grey) for an unknown muscle.
        """
        return HIP_COLOURS.get(muscle[1:], "0.3")

    def pose(self, limb, angles):
        """The leg at hip angle ``angles[0]`` (radians; 0 hanging, positive flexion).

        Parameters
        ----------
        limb : {"R", "L"}
        angles : sequence of one float

        Returns
        -------
        LimbPose
        """
        side = self._side(limb)
        (q,) = angles
        leg = self.body.leg(side)
        tip = insertion_position((0.0, leg.length), q)
        muscles = {}
        for m in leg.muscle_names():
            origin, insertion = leg.attachments(m)
            muscles[side + m] = np.array([origin, insertion_position(insertion, q)], dtype=float)
        top = max(leg.quadriceps_origin[1], leg.biceps_origin[1])
        half = 1.5 * max(abs(leg.quadriceps_origin[0]), abs(leg.biceps_origin[0]))
        return LimbPose(chain=np.array([(0.0, 0.0), tip], dtype=float), hinges=np.zeros((1, 2)),
                        muscles=muscles, ground=np.array([(-half, top), (half, top)], dtype=float))

    def recover_angles(self, recording):
        """Hip angles from the Quadriceps and Biceps lengths, for recordings without ``q_R``, ``q_L``.

        A straight muscle from world point ``o`` to thigh point ``p`` has
        ``L^2 = |o|^2 + |p|^2 - 2 (o_x u - o_y v) cos q - 2 (o_x v + o_y u) sin q``
        with ``p = (u, v)``: linear in ``(cos q, sin q)``. Two muscles give two
        such equations, solved exactly for each sample; ``q = atan2(sin, cos)``.
        Valid only for recordings made with this body's geometry.

        Parameters
        ----------
        recording : Recording
            With channels ``L_XQ`` and ``L_XB`` for every leg ``X`` lacking ``q_X``.

        Returns
        -------
        dict of str to ndarray
            ``{"q_R": ..., "q_L": ...}`` for the legs lacking them.

        Raises
        ------
        ValueError
            If a length channel needed is missing.
        """
        out = {}
        for side in SIDES:
            if f"q_{side}" in recording.sensor_names:
                continue
            need = [f"L_{side}Q", f"L_{side}B"]
            missing = [n for n in need if n not in recording.sensor_names]
            if missing:
                raise ValueError(f"cannot recover q_{side}: the recording lacks {', '.join(missing)}")
            leg = self.body.leg(side)
            rows, rhs = [], []
            for m, name in zip(("Q", "B"), need):
                (ox, oy), (u, v) = leg.attachments(m)
                rows.append((-2.0 * (ox * u - oy * v), -2.0 * (ox * v + oy * u)))
                rhs.append(recording.channel(name) ** 2 - (ox * ox + oy * oy + u * u + v * v))
            cos_sin = np.linalg.solve(np.array(rows), np.vstack(rhs))
            out[f"q_{side}"] = np.arctan2(cos_sin[1], cos_sin[0])
        return out

    @staticmethod
    def _side(limb):
        if limb not in SIDES:
            raise ValueError(f"limb must be one of {', '.join(SIDES)}, got {limb!r}")
        return limb
