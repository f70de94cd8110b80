"""The pose layout of any planar body (:class:`~reflexlite.bodies.PlanarBody`): the six-muscle leg and others.

Drawn from the body's parameters: the chain through its hinges
(``reflexlite.bodies.chain.Chain.joint_positions``), every muscle and
external muscle through its attachment and via points
(``reflexlite.bodies.paths.point_positions``), the pelvis as a bar
over the muscles' pelvic origins. The animation (:mod:`reflexlite.figures.animation`)
takes it like :class:`~reflexlite.figures.pose.HipLayout`; :func:`layout_from_metadata`
picks the right one for a recording.
"""

from __future__ import annotations

import numpy as np

from ..bodies import PELVIS, PlanarBody
from ..bodies.paths import point_positions
from .pose import HIP_COLOURS, HipLayout, LimbPose

#: Colours of the leg's muscles: flexors warm, extensors cool, the two-joint muscles darker.
LEG_COLOURS = {"HF": "firebrick", "HE": "navy", "KE": "royalblue", "KF": "salmon", "RF": "darkred",
               "HAM": "midnightblue", "E1": "darkorange", "E2": "seagreen", "E3": "orange",
               "E4": "mediumseagreen"}


def _joint_channels(side, limb):
    # as reflexlite.model names them: q_R for a one-joint limb, q_Rhip, q_Rknee, ... for longer chains
    if limb.chain.n_joints == 1:
        return (f"q_{side}",)
    return tuple(f"q_{side}{j.name}" for j in limb.chain.joints)


class ChainLayout:
    """The layout of a :class:`~reflexlite.bodies.PlanarBody`, one panel per limb.

    Parameters
    ----------
    body : PlanarBody
    """

    def __init__(self, body):
        if not isinstance(body, PlanarBody):
            raise ValueError(f"body must be a PlanarBody, got {type(body).__name__}")  # noqa: TRY004
        self.body = body
        self.limbs = tuple(body.sides)

    @classmethod
    def from_metadata(cls, metadata):
        """The layout of the body in a recording's metadata (``metadata["model"]["planar_body"]``).

        Parameters
        ----------
        metadata : dict
            A recording's metadata.

        Returns
        -------
        ChainLayout or None
            ``None`` when the metadata holds no such body.
        """
        model = (metadata.get("model") or {}) if isinstance(metadata, dict) else {}
        data = model.get("planar_body") if isinstance(model, dict) else None
        if not isinstance(data, dict):
            return None
        return cls(PlanarBody.from_dict(data))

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
        """The limb's joint-angle channels (``q_Rhip``, ``q_Rknee`` on the leg).

        Parameters
        ----------
        limb : str
            A side of the body (``"R"``).

        Returns
        -------
        tuple of str
        """
        return _joint_channels(limb, self._limb(limb))

    def muscles(self, limb):
        """The limb's muscles then external muscles, side first (``RHF``, ..., ``RE4``).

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
        """A colour per muscle code (:data:`LEG_COLOURS`, the hip's for ``Q`` and ``B``).

        Parameters
        ----------
        muscle : str
            Side and code (``"RHF"``).

        Returns
        -------
        str
        """
        code = muscle[1:]
        return LEG_COLOURS.get(code) or HIP_COLOURS.get(code, "0.3")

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


def layout_from_metadata(metadata):
    """The hip's :class:`HipLayout` or a :class:`ChainLayout` for a recording's metadata.

    Parameters
    ----------
    metadata : dict
        A recording's metadata.

    Returns
    -------
    HipLayout or ChainLayout or None
        ``None`` if neither fits.
    """
    return HipLayout.from_metadata(metadata) or ChainLayout.from_metadata(metadata)
