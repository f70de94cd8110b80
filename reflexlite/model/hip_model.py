"""The thesis's two-leg hip as a :class:`~reflexlite.model.BodyModel`, and the thesis's channel names."""

from __future__ import annotations

import json
from dataclasses import asdict

from ..bodies import hip_body
from ..body import BodyParams
from ..channels import HIP
from .body_model import BodyModel

#: Sensor channels of the thesis: forces (N) then lengths (m) of the leg muscles (``HIP.sensor_names``).
SENSOR_NAMES = HIP.sensor_names
#: Motor channels of the thesis: the leg muscles' commands (``HIP.motor_names``).
MOTOR_NAMES = HIP.motor_names


class HipModel(BodyModel):
    """The thesis's planar two-leg hip with agonist/antagonist muscle pairs and external muscles.

    A thin constructor: the :class:`BodyModel` of
    :func:`~reflexlite.bodies.hip_body` built from the hip's parameter
    record. Its right-hand side is, operation for operation, the hip model's
    before the bodies were general, so ``simulate(..., limbs="joint")``
    gives the old samples bit for bit; the default, limb by limb, differs
    from them by the solver's tolerance only (:mod:`reflexlite.simulation.simulate`
    states the measured differences) and learns the same signs.

    Parameters
    ----------
    body : BodyParams, optional
        Mechanics and geometry; defaults to ``BodyParams()``.
    muscle : HillParams, EccerobotParams or PhysiologicalParams, optional
        Model of the four leg muscles; defaults to ``HillParams()``.
    external : HillParams, optional
        Model of the four external muscles; defaults to ``HillParams()``.

    Attributes
    ----------
    names : Channels
        The names of the model's muscles, motors and sensors and which
        muscle stretches which (:data:`reflexlite.channels.HIP`).

    Notes
    -----
    Muscle rest lengths are fixed by the posture with both legs hanging
    straight down (``q = 0``): a Hill muscle's passive rest length is
    ``rest_fraction`` times its length there; an ECCEROBOT cord carries
    ``pretension`` there with the spool at ``phi = 0``.
    """

    def __init__(self, body=None, muscle=None, external=None):
        body = BodyParams() if body is None else body
        if not isinstance(body, BodyParams):
            raise ValueError(f"body must be a BodyParams, got {type(body).__name__}")
        self._build(body, hip_body(body), muscle, external)

    def describe(self):
        """JSON-friendly summary of the model's parameters (for recording metadata).

        Returns
        -------
        dict
            The muscle model's name, the leg- and external-muscle parameter
            records and the hip's :class:`~reflexlite.body.BodyParams`, with
            tuples as lists (as a saved file reads back).
        """
        summary = {
            "muscle_model": self.muscle_name,
            "muscle": asdict(self.muscle),
            "external": asdict(self.external),
            "body": asdict(self.body),
        }
        return json.loads(json.dumps(summary))  # tuples become lists, as in a saved file

    def __repr__(self):
        return f"HipModel(muscle={self.muscle_name!r}, n_states={self.n_states})"
