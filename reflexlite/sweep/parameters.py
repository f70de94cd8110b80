"""Sweep axes: the scalar fields of the experiment's parameter records.

Every field of :class:`~reflexlite.experiments.config.ExperimentConfig` and of
its ``protocol``, :class:`~reflexlite.protocol.ProtocolParams`, whose type is a
number, a string or a bool (optionally ``None``) is an axis, named as the
field (:data:`ALIASES` lists the two short spellings, ``p`` and
``placement``). The reflex test's settings (``ExperimentConfig.reflex``) are
not: a sweep run is a learning stage and its check. A field added to either
record is an axis at once.

A grid point, ``{axis name: value}``, becomes a configuration by
:func:`experiment_config` (``dataclasses.replace`` on the defaults, so the
records validate every value); :func:`run_params` reads a configuration
back as the full ``{axis name: value}`` of the run, with the protocol's
derived defaults resolved (``ProtocolParams.resolved``).
"""

from __future__ import annotations

import dataclasses
import functools
import inspect
import re
import types
import typing
from dataclasses import dataclass

import numpy as np

from ..experiments.config import ExperimentConfig
from ..protocol import ProtocolParams

#: Axis names that differ from their field's name: field -> axis (the command line's spelling).
ALIASES = {"perturbation_probability": "p", "perturbation_placement": "placement"}

#: The parameter columns of ``results.csv`` when nothing else is given, in grid order
#: (``p`` outermost); other axes given to a grid follow, in the records' order.
DEFAULT_AXES = ("p", "muscle", "threshold", "max_lag", "n_smt", "smt_amplitude", "smt_wait",
                "noise_magnitude", "noise_step", "perturbation_amplitude", "placement")

#: How a LIST item is read, by field type (the first that a field's type admits).
_KINDS = (bool, int, float, str)


@dataclass(frozen=True)
class Axis:
    """One sweepable field.

    Attributes
    ----------
    name : str
        The axis's name: the field's, or its alias (``p``).
    field : str
        The field of the record.
    record : type
        :class:`ExperimentConfig` or :class:`ProtocolParams`.
    kind : type
        ``bool``, ``int``, ``float`` or ``str``: how a LIST item is read.
    optional : bool
        Whether ``None`` is a value (``none`` in a LIST).
    default : object
        The record's default.
    doc : str
        The record's description of the field (its docstring, first sentence).
    """

    name: str
    field: str
    record: type
    kind: type
    optional: bool
    default: object
    doc: str

    @property
    def option(self):  # property: numpydoc ignore=RT01
        """The command-line option, ``--name`` with dashes."""
        return "--" + self.name.replace("_", "-")

    def coerce(self, value):
        """``value`` as the record takes it: NumPy scalars as Python ones, ``2.0`` as 2 on an int axis.

        Anything else is left as it is for the record to accept or reject.

        Parameters
        ----------
        value : object
            A grid value of this axis.

        Returns
        -------
        object
            The value to pass to the record.
        """
        if isinstance(value, np.generic):
            value = value.item()
        if self.kind is int and isinstance(value, float) and value.is_integer():
            return int(value)
        if self.kind is float and isinstance(value, int) and not isinstance(value, bool):
            return float(value)
        return value


def _doc_of(record):
    """Field name -> first sentence of its entry in the record's numpydoc Parameters section."""
    lines = inspect.cleandoc(record.__doc__ or "").splitlines()
    docs, names, body, options, inside = {}, [], [], None, False

    def flush():
        words = re.sub(r":\w+:`~?(?:[\w.]+\.)?(\w+)`", r"\1", " ".join(" ".join(body).split()))
        sentence = re.split(r"(?<=\.)\s+(?=[A-Z])", words.replace("``", ""), maxsplit=1)[0]
        if options:
            sentence = f"{sentence.rstrip('.')}; one of {options}"
        docs.update((name, sentence.rstrip(".")) for name in names)

    for i, line in enumerate(lines):
        ruler = i + 1 < len(lines) and re.fullmatch(r"-+", lines[i + 1].strip()) is not None
        if ruler:  # a section header
            if inside:
                break
            inside = line.strip() == "Parameters"
        elif inside and line and not line[0].isspace() and not re.fullmatch(r"-+", line):
            flush()
            head, _, spec = line.partition(" : ")
            names, body = [n.strip() for n in head.split(",")], []
            choices = re.match(r"\{(.*?)\}", spec.strip())  # {"hill", "eccerobot"}: say so
            options = choices.group(1).replace('"', "") if choices else None
        elif inside and names:
            body.append(line)
    flush()
    return docs


def _kind(hint):
    """``(kind, optional)`` of a field's type, or None when it is not a scalar."""
    union = isinstance(hint, types.UnionType) or typing.get_origin(hint) is typing.Union
    args = typing.get_args(hint) if union else (hint,)
    kinds = [k for k in _KINDS if k in args]
    return (kinds[0], type(None) in args) if kinds else None


@functools.lru_cache(maxsize=None)
def _axes():
    found = {}
    for record in (ExperimentConfig, ProtocolParams):
        hints, docs = typing.get_type_hints(record), _doc_of(record)
        for f in dataclasses.fields(record):
            kind = _kind(hints[f.name])
            if kind is None:
                continue
            name = ALIASES.get(f.name, f.name)
            if name in found:
                raise RuntimeError(f"sweep axis {name!r} is a field of both {found[name].record.__name__} "
                                   f"and {record.__name__}")  # pragma: no cover - a design error
            default = f.default if f.default is not dataclasses.MISSING else f.default_factory()
            found[name] = Axis(name, f.name, record, kind[0], kind[1], default, docs.get(f.name, f.name))
    ordered = [found[n] for n in DEFAULT_AXES] + [a for n, a in found.items() if n not in DEFAULT_AXES]
    return types.MappingProxyType({a.name: a for a in ordered})


def axes():
    """Every sweep axis by name, the default columns first (:data:`DEFAULT_AXES`), then the others.

    Returns
    -------
    mapping of str to Axis
    """
    return _axes()


def experiment_config(point):
    """The :class:`ExperimentConfig` of a grid point (``{axis name: value}``; missing axes at their defaults).

    Parameters
    ----------
    point : dict
        Values by axis name.

    Returns
    -------
    ExperimentConfig

    Raises
    ------
    ValueError
        For an unknown axis, or a value the records reject (their message).
    """
    known = axes()
    top, protocol = {}, {}
    for name, value in point.items():
        axis = known.get(name)
        if axis is None:
            raise ValueError(f"unknown sweep parameter {name!r}; known: {', '.join(known)}")
        (protocol if axis.record is ProtocolParams else top)[axis.field] = value
    base = ExperimentConfig()
    return dataclasses.replace(base, protocol=dataclasses.replace(base.protocol, **protocol), **top)


def run_params(config):
    """A run's parameters: every axis's value in ``config``, derived defaults resolved (protocol's, rule's).

    Parameters
    ----------
    config : ExperimentConfig

    Returns
    -------
    dict
        ``{axis name: value}`` for every axis, in :func:`axes` order.
    """
    records = {ExperimentConfig: config.resolved(), ProtocolParams: config.protocol.resolved()}
    return {name: getattr(records[a.record], a.field) for name, a in axes().items()}
