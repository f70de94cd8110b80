"""Channel names of a body: its muscles, motors and sensors, and which muscle does what to which.

A :class:`Channels` record holds everything the rest of the package needs to
know about a body's names: the *leg muscles* (each with a motor ``M_X`` and
two sensors, its force ``F_X`` and its length ``L_X``), the *external
muscles* (driven by the environment: stimuli and perturbations, no motor),
each leg muscle's *antagonist*, the external muscle that *stretches* it, the
*limb* every muscle belongs to and a readable *label*. Code that needs a name
asks the record (``channels.motor("RQ")``, ``channels.stretcher["RQ"]``)
instead of slicing strings, so that a body with other muscles brings its own
record: the model exposes its record as ``model.names``, a body builds it
(:meth:`~reflexlite.bodies.planar.PlanarBody.channels`), and the thesis's
hip's is :data:`reflexlite.bodies.hip.HIP`.

Channel names are ``<kind>_<muscle>`` with the kind :data:`MOTOR`,
:data:`FORCE` or :data:`LENGTH` (the recording format's convention:
:mod:`reflexlite.recording.record`).
"""

from __future__ import annotations

from dataclasses import dataclass
from types import MappingProxyType

#: Kind prefix of a motor channel (``M_RQ``).
MOTOR = "M"
#: Kind prefix of a force sensor (``F_RQ``).
FORCE = "F"
#: Kind prefix of a length sensor (``L_RQ``).
LENGTH = "L"


def _frozen(name, mapping):
    try:
        return MappingProxyType(dict(mapping))
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be a mapping of muscle names, got {mapping!r}") from None


@dataclass(frozen=True)
class Channels:  # dataclass fields: numpydoc ignore=PR02
    """The channel names of one body (an immutable record).

    Parameters
    ----------
    leg : tuple of str
        Leg muscles, in motor order: each has a motor and a force and a
        length sensor.
    external : tuple of str
        External muscles (no motor, no sensors of the learner).
    antagonist : mapping of str to str
        Every leg muscle to its antagonist (a leg muscle).
    stretcher : mapping of str to str
        Every leg muscle to the external muscle that stretches it.
    limb : mapping of str to str
        Every muscle (leg and external) to its limb, e.g. ``"R"``.
    label : mapping of str to str
        Every muscle to a readable name, e.g. ``"Quadriceps Femoris"``.

    Raises
    ------
    ValueError
        If a name repeats, or a map misses a muscle or points outside its
        set (an antagonist that is not a leg muscle, a stretcher that is not
        an external one).
    """

    leg: tuple
    external: tuple
    antagonist: MappingProxyType
    stretcher: MappingProxyType
    limb: MappingProxyType
    label: MappingProxyType

    def __post_init__(self):
        set_ = object.__setattr__
        for name in ("leg", "external"):
            value = getattr(self, name)
            if isinstance(value, str) or not all(isinstance(m, str) and m for m in value):
                raise ValueError(f"{name} must be a sequence of muscle names, got {value!r}")
            set_(self, name, tuple(value))
        names = self.leg + self.external
        if len(set(names)) != len(names) or not self.leg:
            raise ValueError(f"leg and external must name distinct muscles, at least one leg muscle; "
                             f"got {names}")
        wanted = {"antagonist": (self.leg, set(self.leg)), "stretcher": (self.leg, set(self.external)),
                  "limb": (names, None), "label": (names, None)}
        for name, (keys, values) in wanted.items():
            mapping = _frozen(name, getattr(self, name))
            missing = [m for m in keys if m not in mapping]
            extra = [m for m in mapping if m not in keys]
            if missing or extra:
                raise ValueError(f"{name} must map exactly the muscles {list(keys)}; "
                                 f"missing {missing}, unexpected {extra}")
            if values is not None and not set(mapping.values()) <= values:
                raise ValueError(f"{name} must map to the muscles {sorted(values)}, got {dict(mapping)}")
            set_(self, name, mapping)
        table = {self.motor(m): m for m in self.leg}
        table.update((f"{kind}_{m}", m) for m in names for kind in (FORCE, LENGTH))
        set_(self, "_by_channel", MappingProxyType(table))

    def __hash__(self):
        return hash((self.leg, self.external, *(tuple(sorted(getattr(self, n).items()))
                                                for n in ("antagonist", "stretcher", "limb", "label"))))

    def __reduce__(self):  # the read-only maps do not pickle; rebuild from plain dicts
        return (type(self), (self.leg, self.external, dict(self.antagonist), dict(self.stretcher),
                             dict(self.limb), dict(self.label)))

    @property
    def actuators(self):  # property: numpydoc ignore=RT01
        """All muscles, leg muscles first (the column order of a schedule)."""
        return self.leg + self.external

    def motor(self, muscle):
        """Name of the motor channel of leg muscle ``muscle`` (``"RQ"`` -> ``"M_RQ"``).

        Parameters
        ----------
        muscle : str
            A leg muscle.

        Returns
        -------
        str
            The motor channel's name.

        Raises
        ------
        ValueError
            If ``muscle`` is not one of the leg muscles.
        """
        return f"{MOTOR}_{self._leg(muscle)}"

    def force(self, muscle):
        """Name of the force sensor of ``muscle`` (``"RQ"`` -> ``"F_RQ"``; external muscles too).

        Parameters
        ----------
        muscle : str
            A leg or external muscle.

        Returns
        -------
        str
            The force channel's name.

        Raises
        ------
        ValueError
            If ``muscle`` is none of this body's muscles.
        """
        return f"{FORCE}_{self._any(muscle)}"

    def length(self, muscle):
        """Name of the length sensor of ``muscle`` (``"RQ"`` -> ``"L_RQ"``; external muscles too).

        Parameters
        ----------
        muscle : str
            A leg or external muscle.

        Returns
        -------
        str
            The length channel's name.

        Raises
        ------
        ValueError
            If ``muscle`` is none of this body's muscles.
        """
        return f"{LENGTH}_{self._any(muscle)}"

    @property
    def motor_names(self):  # property: numpydoc ignore=RT01
        """The motor channels, one per leg muscle."""
        return tuple(self.motor(m) for m in self.leg)

    @property
    def sensor_names(self):  # property: numpydoc ignore=RT01
        """The learner's sensor channels: every leg muscle's force, then every length."""
        return tuple(self.force(m) for m in self.leg) + tuple(self.length(m) for m in self.leg)

    def muscle_of(self, channel):
        """The muscle a motor, force or length channel belongs to (``"L_RQ"`` -> ``"RQ"``).

        Parameters
        ----------
        channel : str
            A motor, force or length channel name.

        Returns
        -------
        str
            The muscle's name.

        Raises
        ------
        ValueError
            If ``channel`` is none of this body's motor, force or length
            channels.
        """
        try:
            return self._by_channel[channel]
        except (KeyError, TypeError):
            raise ValueError(f"{channel!r} is not a motor, force or length channel of the muscles "
                             f"{', '.join(self.actuators)}") from None

    def limb_of(self, channel):
        """The limb of a motor, force or length channel, or None for any other name.

        Parameters
        ----------
        channel : object
            A channel name (anything else gives None).

        Returns
        -------
        str or None
            The limb, e.g. ``"R"``.
        """
        muscle = self._by_channel.get(channel) if isinstance(channel, str) else None
        return None if muscle is None else self.limb[muscle]

    def limb_muscles(self, limb):
        """The leg muscles of ``limb``, in motor order (``"R"`` -> ``("RQ", "RB")``).

        Parameters
        ----------
        limb : str
            A limb of this body, e.g. ``"R"``.

        Returns
        -------
        tuple of str
            Its leg muscles.

        Raises
        ------
        ValueError
            If no leg muscle belongs to ``limb``.
        """
        muscles = tuple(m for m in self.leg if self.limb[m] == limb)
        if not muscles:
            raise ValueError(f"limb must be one of {sorted(set(self.limb.values()))}, got {limb!r}")
        return muscles

    def _leg(self, muscle):
        if muscle not in self.leg:
            raise ValueError(f"muscle must be one of the leg muscles {', '.join(self.leg)}, got {muscle!r}")
        return muscle

    def _any(self, muscle):
        if muscle not in self.leg and muscle not in self.external:
            raise ValueError(f"muscle must be one of {', '.join(self.actuators)}, got {muscle!r}")
        return muscle
