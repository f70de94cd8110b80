"""Muscle models: the two-element Hill muscle, the ECCEROBOT actuator and a physiological muscle.

- :mod:`~reflexlite.muscles.hill` -- the thesis's Hill muscle (eq. 1);
- :mod:`~reflexlite.muscles.eccerobot` -- the ECCEROBOT actuator: motor, gearbox, kiteline and
  shock cord (eqs. 2-5, Table 4.1);
- :mod:`~reflexlite.muscles.physiological` -- a Hill-type muscle-tendon unit with activation
  dynamics (not in the thesis), its curves in :mod:`~reflexlite.muscles.physiological_law`;
- :mod:`~reflexlite.muscles.law` -- ``MuscleLaw``, what every model binds to a path
  (the extension point for a new muscle model).
"""

from .eccerobot import EccerobotMuscle, EccerobotParams
from .hill import HillMuscle, HillParams
from .law import MuscleLaw
from .physiological import PhysiologicalMuscle, PhysiologicalParams

#: Muscle-model names accepted by :func:`muscle_params`.
MUSCLE_MODELS = {"hill": HillParams, "eccerobot": EccerobotParams, "physiological": PhysiologicalParams}


def muscle_params(name, **overrides):
    """Parameter record of the muscle model ``name`` (a key of :data:`MUSCLE_MODELS`).

    Parameters
    ----------
    name : str
        Model name.
    **overrides
        Fields to change from the defaults.

    Returns
    -------
    HillParams or EccerobotParams or PhysiologicalParams
        The record, validated.

    Raises
    ------
    ValueError
        If ``name`` is no muscle model, an override is no field of its record, or a value is
        invalid.
    """
    try:
        cls = MUSCLE_MODELS[name]
    except KeyError:
        raise ValueError(f"muscle must be one of {sorted(MUSCLE_MODELS)}, got {name!r}") from None
    known = set(cls.__dataclass_fields__)
    unknown = sorted(set(overrides) - known)
    if unknown:
        raise ValueError(f"{name} muscle has no parameter {unknown[0]!r}; known: {', '.join(sorted(known))}")
    return cls(**overrides)


__all__ = [
    "MUSCLE_MODELS",
    "EccerobotMuscle",
    "EccerobotParams",
    "HillMuscle",
    "HillParams",
    "MuscleLaw",
    "PhysiologicalMuscle",
    "PhysiologicalParams",
    "muscle_params",
]
