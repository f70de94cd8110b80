"""The NPZ format of a recording: its writer and its reader.

The format is specified in :mod:`reflexlite.recording.files`. The archive is read with
``allow_pickle=False``; every error names the file and the array.
"""

from __future__ import annotations

import json
import zipfile
import zlib

import numpy as np

from ._format import _check_version, _file_info

# The contract is that every bad input raises ValueError (naming the field),
# even where the problem is a wrong type, so callers only need to catch one class.
# ruff: noqa: TRY004

_NPZ_REQUIRED = ("time", "motor", "sensor", "motor_names", "sensor_names")
_ZIP_MAGIC = (b"PK\x03\x04", b"PK\x05\x06")


def _write_npz(rec, f):
    info = _file_info(rec)
    np.savez(
        f,
        format_version=np.array(info["format_version"], dtype=np.int64),
        producer=np.array(info["producer"], dtype=str),
        units=np.array(json.dumps(info["units"]), dtype=str),
        time=rec.time,
        motor=rec.motor,
        sensor=rec.sensor,
        motor_names=np.array(rec.motor_names, dtype=str),
        sensor_names=np.array(rec.sensor_names, dtype=str),
        metadata=np.array(json.dumps(rec.metadata, allow_nan=False), dtype=str),
    )


def _read_npz(path):
    # Open the file ourselves: np.load(path) leaks its file handle when the
    # archive is corrupt.
    with open(path, "rb") as fh:
        return _read_npz_file(fh, f"NPZ file '{path}'")


def _not_zip(head, where):
    """The error for a file whose first bytes are not a zip archive's."""
    if head.startswith(b"\x93NUMPY"):
        return ValueError(f"{where} holds a single .npy array, not an NPZ archive")
    try:
        head.decode("utf-8")
        looks = "it is text (a CSV file? then name it .csv)" if head.strip() else "it is empty"
    except UnicodeDecodeError:
        looks = "its first bytes are not those of a zip archive"
    return ValueError(f"{where} is not an NPZ archive (a zip file of .npy arrays): {looks}")


def _read_npz_file(fh, where):
    head = fh.read(64)
    fh.seek(0)
    if not head.startswith(_ZIP_MAGIC):
        raise _not_zip(head, where)
    try:
        archive = np.load(fh, allow_pickle=False)
    except (OSError, ValueError, EOFError, zipfile.BadZipFile) as exc:
        raise ValueError(f"{where} is not a valid NPZ archive ({exc})") from None
    if not isinstance(archive, np.lib.npyio.NpzFile):
        raise ValueError(f"{where} holds a single .npy array, not an NPZ archive")
    with archive:
        for key in _NPZ_REQUIRED:
            if key not in archive.files:
                raise ValueError(f"{where} has no array {key!r}")

        def get(key):
            try:
                return archive[key]
            except (OSError, ValueError, EOFError, zipfile.BadZipFile, zlib.error) as exc:
                raise ValueError(f"{where}: array {key!r} cannot be read ({exc})") from None

        version = 0
        if "format_version" in archive.files:
            raw = get("format_version")
            if raw.ndim != 0 or raw.dtype.kind not in "iu":
                raise ValueError(f"{where}: array 'format_version' must be a 0-d integer, "
                                 f"got dtype {raw.dtype} and shape {raw.shape}")
            version = int(raw)
        _check_version(version, where)
        out = {key: get(key) for key in ("time", "motor", "sensor")}
        for key in ("motor_names", "sensor_names"):
            names = get(key)
            if names.dtype.kind != "U" or names.ndim != 1:
                raise ValueError(
                    f"{where}: array {key!r} must be a 1-D unicode string array, "
                    f"got dtype {names.dtype} and shape {names.shape}"
                )
            out[key] = names.tolist()
        out["metadata"] = {}
        if "metadata" in archive.files:
            meta = get("metadata")
            if meta.dtype.kind != "U" or meta.ndim != 0:
                raise ValueError(
                    f"{where}: array 'metadata' must be a 0-d unicode string holding JSON, "
                    f"got dtype {meta.dtype} and shape {meta.shape}"
                )
            try:
                out["metadata"] = json.loads(str(meta))
            except ValueError as exc:
                raise ValueError(f"{where}: array 'metadata' is not valid JSON ({exc})") from None
            if not isinstance(out["metadata"], dict):
                raise ValueError(f"{where}: array 'metadata' must hold a JSON object")
        if "units" in archive.files:
            out["units"] = _json_object(get("units"), "units", where)
    return out


def _json_object(array, key, where):
    if array.dtype.kind != "U" or array.ndim != 0:
        raise ValueError(f"{where}: array {key!r} must be a 0-d unicode string holding JSON, "
                         f"got dtype {array.dtype} and shape {array.shape}")
    try:
        value = json.loads(str(array))
    except ValueError as exc:
        raise ValueError(f"{where}: array {key!r} is not valid JSON ({exc})") from None
    if not isinstance(value, dict):
        raise ValueError(f"{where}: array {key!r} must hold a JSON object")
    return value
