"""The facts every recording file states: the format version, the producer, the units.

Shared by the NPZ (:mod:`reflexlite.recording.npz`) and CSV (:mod:`reflexlite.recording.csv`)
writers and readers; the format is specified in :mod:`reflexlite.recording.files`.
"""

from __future__ import annotations

from .._version import __version__

#: Version of the formats this package writes, and the newest it reads.
FORMAT_VERSION = 1


def _producer():
    return f"reflexlite {__version__}"


def _file_info(rec):
    """The format facts a file states: version, producer, units (time included)."""
    return {"format_version": FORMAT_VERSION, "producer": _producer(), "units": {"time": "s", **rec.units}}


def _check_version(version, where):
    if version > FORMAT_VERSION:
        raise ValueError(f"{where} has format version {version}, newer than this reflexlite ({__version__}) "
                         f"reads (up to {FORMAT_VERSION}); upgrade reflexlite to read it")
