"""Sampled motor commands and sensor values, and their two file formats.

A :class:`Recording` holds one experiment (simulated or from a real robot):
a time axis, the motor commands sent and the sensor values read at each
sample. It validates everything on construction, is immutable (its arrays are
read-only copies) and can be saved to and loaded from the two formats below.
These formats are a public contract: users bring their own robot recordings in
them, so the loaders are strict and every error names the file, the line or
array, and the channel concerned.

Channels
--------
Every channel has a name. Motor channel names start with ``"M_"`` (e.g.
``"M_RQ"``, the command of the right Quadriceps); sensor channel names do not
(e.g. ``"F_RQ"``, ``"L_RQ"``, ``"q_R"``). A name must be non-empty, printable,
without leading or trailing whitespace, without ``,``, ``"`` or ``'`` (so that
it can be a CSV header cell without quoting) and must not be ``"time"``.
Names are unique within a recording.

NPZ format (``.npz``, recommended)
----------------------------------
A NumPy ``.npz`` archive (as written by :func:`numpy.savez`) holding:

``time``
    float array of shape ``(T,)``, seconds, finite, strictly increasing,
    ``T >= 1``.
``motor``
    float array of shape ``(T, M)``, ``M >= 1``, finite; column ``j`` is
    channel ``motor_names[j]``.
``sensor``
    float array of shape ``(T, S)``, ``S >= 1``, finite; column ``j`` is
    channel ``sensor_names[j]``.
``motor_names``, ``sensor_names``
    1-D unicode string arrays (dtype ``<U...``) of length ``M`` and ``S``.
``metadata`` (optional)
    0-d unicode string array holding a JSON object; missing means ``{}``.

The archive is read with ``allow_pickle=False``, so object arrays are
rejected. Integer and boolean numeric arrays are accepted and converted to
float64. Arrays with other names are ignored.

CSV format (``.csv``)
---------------------
UTF-8 text (a leading byte-order mark is tolerated), comma separated, ``\\n``
or ``\\r\\n`` line endings:

* The first line is the header: one name per column. It must contain exactly
  one ``time`` column (written first by :meth:`Recording.save`, but accepted
  in any position). Columns whose name starts with ``M_`` are motor channels,
  every other column is a sensor channel; both keep their order in the
  header. At least one motor and one sensor column are required.
* Every following line is one sample and has exactly as many fields as the
  header. Each cell is a finite decimal number as understood by Python's
  :class:`float` (surrounding whitespace is ignored); ``nan`` and ``inf`` are
  rejected. The ``time`` column must be strictly increasing.
* Blank lines at the end of the file are ignored; a blank line anywhere else
  is an error.

:meth:`Recording.save` writes every value with :func:`repr`, the shortest
string that reads back as the same float64, so a CSV round trip is exact.
**Metadata is not stored in CSV**; a loaded CSV recording gets
``metadata = {"source": "<path>"}``.

Saving is atomic: the data are written to a temporary file in the target's
directory, which then replaces the target in one step, so a failed save never
leaves a half-written file behind (and an existing file survives intact).
"""

from __future__ import annotations

import csv
import io
import json
import math
import zipfile
import zlib
from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np

from . import _validate as check
from ._atomic import write_atomic

# The contract is that every bad input raises ValueError (naming the field),
# even where the problem is a wrong type, so callers only need to catch one class.
# ruff: noqa: TRY004

__all__ = ["MOTOR_PREFIX", "TIME_COLUMN", "Recording", "load_recording"]

#: Prefix that marks a motor channel name.
MOTOR_PREFIX = "M_"
#: Reserved name of the time column in the CSV format.
TIME_COLUMN = "time"

_FORMATS = (".npz", ".csv")
# Characters that would need CSV quoting (or break naive CSV readers).
_FORBIDDEN_IN_NAMES = (",", '"', "'")
_NPZ_REQUIRED = ("time", "motor", "sensor", "motor_names", "sensor_names")
# How many channel names __repr__ shows before abbreviating.
_REPR_MAX_NAMES = 6


# --------------------------------------------------------------------------
# Validation helpers
# --------------------------------------------------------------------------


def _names(field_name, kind, value):
    """Validate a sequence of channel names and return it as a tuple of str."""
    if isinstance(value, (str, bytes)):
        # tuple("M_RQ") would silently give four one-letter names.
        raise ValueError(f"{field_name} must be a sequence of names, got the single string {value!r}")
    try:
        items = list(value)
    except TypeError:
        raise ValueError(f"{field_name} must be a sequence of names, got {type(value).__name__}") from None
    names = []
    for i, name in enumerate(items):
        if not isinstance(name, str):
            raise ValueError(f"{field_name}[{i}] must be a str, got {type(name).__name__} {name!r}")
        name = str(name)  # np.str_ -> str
        _check_name(kind, i, name)
        names.append(name)
    seen = set()
    for name in names:
        if name in seen:
            raise ValueError(f"duplicate {kind} name {name!r} in {field_name}")
        seen.add(name)
    return tuple(names)


def _check_name(kind, index, name):
    """Raise unless ``name`` is a valid ``kind`` ("motor"/"sensor") channel name."""
    if name == "":
        raise ValueError(f"{kind} name at position {index} is empty")
    if name != name.strip():
        raise ValueError(f"{kind} name {name!r} must not have leading or trailing whitespace")
    if not name.isprintable():
        raise ValueError(f"{kind} name {name!r} must not contain newlines or other control characters")
    for char in _FORBIDDEN_IN_NAMES:
        if char in name:
            raise ValueError(
                f"{kind} name {name!r} must not contain {char!r} (it would break the CSV format)"
            )
    if name == TIME_COLUMN:
        raise ValueError(f"{kind} name {name!r} is reserved for the time column")
    if kind == "motor" and not name.startswith(MOTOR_PREFIX):
        raise ValueError(f"motor name {name!r} must start with {MOTOR_PREFIX!r}")
    if kind == "sensor" and name.startswith(MOTOR_PREFIX):
        raise ValueError(f"sensor name {name!r} must not start with {MOTOR_PREFIX!r} (that marks a motor)")


def _float_array(name, value):
    """``value`` as a new float64 array; reject non-numeric and ragged input."""
    try:
        raw = np.asarray(value)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"{name} must be a rectangular numeric array ({exc})") from None
    # Only real numbers: strings would be parsed, complex values truncated.
    if raw.dtype.kind not in "biuf":
        raise ValueError(f"{name} must be a real numeric array, got dtype {raw.dtype}")
    return np.array(raw, dtype=np.float64, copy=True)


def _check_channels(name, arr, names, n_samples):
    """Check shape and finiteness of the 2-D ``motor`` or ``sensor`` array."""
    if arr.ndim != 2:
        raise ValueError(f"{name} must be 2-dimensional (samples x channels), got shape {arr.shape}")
    rows, cols = arr.shape
    if rows != n_samples:
        raise ValueError(f"{name} has {rows} rows but time has {n_samples} samples")
    if cols != len(names):
        raise ValueError(f"{name} has {cols} columns but {name}_names has {len(names)} names")
    if cols == 0:
        raise ValueError(f"{name} must have at least one channel, got none")
    bad = ~np.isfinite(arr)
    if bad.any():
        sample, col = (int(i) for i in np.argwhere(bad)[0])
        raise ValueError(
            f"{name} channel {names[col]!r} contains a non-finite value "
            f"({float(arr[sample, col])}) at sample {sample}"
        )


def _check_metadata(metadata):
    """Return a deep copy of ``metadata``, raising unless it is a JSON object."""
    if not isinstance(metadata, dict):
        raise ValueError(f"metadata must be a dict, got {type(metadata).__name__}")
    try:
        text = json.dumps(metadata, allow_nan=False)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"metadata must be JSON-serialisable: {exc}") from None
    copy = json.loads(text)
    # Int keys and tuples would come back as str keys and lists after a save.
    if copy != metadata:
        raise ValueError(
            "metadata must survive a JSON round trip unchanged (use str keys and lists instead of tuples)"
        )
    return copy


def _name_list(argname, value):
    """A user-given list of channel names as a list (a bare string is an error)."""
    if isinstance(value, str):
        raise ValueError(
            f"{argname} must be a list of channel names, got the string {value!r}; use [{value!r}]"
        )
    return list(value)


def _format_of(path, action):
    """The lower-case suffix of ``path``, raising unless it is a supported format."""
    suffix = path.suffix.lower()
    if suffix not in _FORMATS:
        shown = repr(path.suffix) if path.suffix else "no suffix"
        raise ValueError(f"cannot {action} '{path}': unsupported file suffix {shown}; use '.npz' or '.csv'")
    return suffix


# --------------------------------------------------------------------------
# The record
# --------------------------------------------------------------------------


@dataclass(frozen=True, eq=False)
class Recording:
    """Sampled motor commands and sensor values on a common time axis.

    Parameters
    ----------
    time : array_like, shape (T,)
        Sample times in seconds; finite and strictly increasing, ``T >= 1``.
    motor : array_like, shape (T, M)
        Motor commands, one column per motor channel, ``M >= 1``, finite.
    sensor : array_like, shape (T, S)
        Sensor values, one column per sensor channel, ``S >= 1``, finite.
    motor_names : sequence of str, length M
        Motor channel names; each starts with ``"M_"``.
    sensor_names : sequence of str, length S
        Sensor channel names; none starts with ``"M_"``.
    metadata : dict, optional
        JSON-serialisable information about the recording (stored in NPZ,
        not in CSV).

    Raises
    ------
    ValueError
        If any field is invalid; the message names the field or channel.

    Notes
    -----
    The arrays are float64 copies of the inputs and are read-only, and
    ``metadata`` is a deep copy, so later changes to the inputs do not affect
    the recording. Equality is identity (``eq=False``): compare the arrays to
    compare contents.

    See the module docstring for the channel-name rules and file formats.

    Examples
    --------
    >>> rec = Recording(time=[0.0, 0.1], motor=[[0.0], [1.0]],
    ...                 sensor=[[5.0], [6.0]], motor_names=["M_RQ"],
    ...                 sensor_names=["F_RQ"])
    >>> rec.channel("F_RQ")
    array([5., 6.])
    """

    time: np.ndarray
    motor: np.ndarray
    sensor: np.ndarray
    motor_names: tuple[str, ...]
    sensor_names: tuple[str, ...]
    metadata: dict = field(default_factory=dict)

    def __post_init__(self):
        set_ = object.__setattr__  # the dataclass is frozen
        motor_names = _names("motor_names", "motor", self.motor_names)
        sensor_names = _names("sensor_names", "sensor", self.sensor_names)

        time = _float_array("time", self.time)
        if time.ndim != 1:
            raise ValueError(f"time must be 1-dimensional, got shape {time.shape}")
        if time.size == 0:
            raise ValueError("time must have at least one sample, got none")
        bad = ~np.isfinite(time)
        if bad.any():
            i = int(np.flatnonzero(bad)[0])
            raise ValueError(f"time contains a non-finite value ({float(time[i])}) at sample {i}")
        steps = np.flatnonzero(np.diff(time) <= 0.0)
        if steps.size:
            i = int(steps[0])
            raise ValueError(
                f"time must be strictly increasing (time[{i + 1}] = {float(time[i + 1])!r}"
                f" <= time[{i}] = {float(time[i])!r})"
            )

        motor = _float_array("motor", self.motor)
        _check_channels("motor", motor, motor_names, time.size)
        sensor = _float_array("sensor", self.sensor)
        _check_channels("sensor", sensor, sensor_names, time.size)
        metadata = _check_metadata(self.metadata)

        for arr in (time, motor, sensor):
            arr.setflags(write=False)
        set_(self, "time", time)
        set_(self, "motor", motor)
        set_(self, "sensor", sensor)
        set_(self, "motor_names", motor_names)
        set_(self, "sensor_names", sensor_names)
        set_(self, "metadata", metadata)

    # ------------------------------------------------------------------
    # Summary properties
    # ------------------------------------------------------------------

    @property
    def n_samples(self):
        """int: Number of samples ``T``."""
        return int(self.time.size)

    @property
    def duration(self):
        """float: ``time[-1] - time[0]`` in seconds (0.0 for a single sample)."""
        return float(self.time[-1] - self.time[0])

    @property
    def sample_rate(self):
        """float: ``1 / median(diff(time))`` in Hz.

        Raises
        ------
        ValueError
            If the recording has fewer than 2 samples.
        """
        if self.n_samples < 2:
            raise ValueError(f"sample_rate needs at least 2 samples, the recording has {self.n_samples}")
        return float(1.0 / np.median(np.diff(self.time)))

    @property
    def names(self):
        """tuple of str: All channel names, motors first then sensors."""
        return self.motor_names + self.sensor_names

    # ------------------------------------------------------------------
    # Access and sub-selection
    # ------------------------------------------------------------------

    def _unknown(self, name, where="", kind="", known=None):
        known = self.names if known is None else known
        return ValueError(f"unknown channel {name!r}{where}; known {kind}channels: {', '.join(known)}")

    def channel(self, name):
        """Samples of one motor or sensor channel.

        Parameters
        ----------
        name : str
            A name from ``motor_names`` or ``sensor_names``.

        Returns
        -------
        numpy.ndarray, shape (T,)
            A read-only view of that column.

        Raises
        ------
        ValueError
            If ``name`` is not a channel of this recording.
        """
        if name in self.motor_names:
            return self.motor[:, self.motor_names.index(name)]
        if name in self.sensor_names:
            return self.sensor[:, self.sensor_names.index(name)]
        raise self._unknown(name)

    def select(self, motors=None, sensors=None):
        """A new recording with only some channels.

        Parameters
        ----------
        motors : list of str, optional
            Motor channels to keep, in this order; ``None`` keeps all.
        sensors : list of str, optional
            Sensor channels to keep, in this order; ``None`` keeps all.

        Returns
        -------
        Recording
            Same time axis and metadata, selected channels only.

        Raises
        ------
        ValueError
            If a name is unknown or of the wrong kind, a selection is empty
            (a recording needs at least one motor and one sensor) or a name is
            repeated.
        """
        motor_names = self.motor_names if motors is None else _name_list("motors", motors)
        sensor_names = self.sensor_names if sensors is None else _name_list("sensors", sensors)
        for name in motor_names:
            if name not in self.motor_names:
                raise self._unknown(name, " in motors", "motor ", self.motor_names)
        for name in sensor_names:
            if name not in self.sensor_names:
                raise self._unknown(name, " in sensors", "sensor ", self.sensor_names)
        motor_idx = [self.motor_names.index(n) for n in motor_names]
        sensor_idx = [self.sensor_names.index(n) for n in sensor_names]
        return replace(
            self,
            motor=self.motor[:, motor_idx],
            sensor=self.sensor[:, sensor_idx],
            motor_names=tuple(motor_names),
            sensor_names=tuple(sensor_names),
        )

    def time_slice(self, start=None, stop=None):
        """A new recording with the samples ``start <= time < stop``.

        Parameters
        ----------
        start : float, optional
            First time to keep (inclusive); ``None`` means from the beginning.
        stop : float, optional
            Time to stop before (exclusive); ``None`` means to the end.

        Returns
        -------
        Recording
            The selected samples; times are not shifted to start at zero.

        Raises
        ------
        ValueError
            If ``start``/``stop`` is not finite or no sample lies in the range.
        """
        keep = np.ones(self.n_samples, dtype=bool)
        if start is not None:
            keep &= self.time >= check.finite("start", start)
        if stop is not None:
            keep &= self.time < check.finite("stop", stop)
        if not keep.any():
            raise ValueError(
                f"time_slice(start={start!r}, stop={stop!r}) selects no samples; "
                f"the recording spans {float(self.time[0])!r}–{float(self.time[-1])!r} s"
            )
        return replace(self, time=self.time[keep], motor=self.motor[keep], sensor=self.sensor[keep])

    # ------------------------------------------------------------------
    # Files
    # ------------------------------------------------------------------

    def save(self, path):
        """Write the recording to ``path`` atomically.

        Parameters
        ----------
        path : str or os.PathLike
            Target file; the suffix (``.npz`` or ``.csv``, any case) picks the
            format described in the module docstring. CSV drops the metadata.

        Returns
        -------
        pathlib.Path
            ``path`` as a :class:`~pathlib.Path`.

        Raises
        ------
        ValueError
            If the suffix is not supported.
        FileNotFoundError
            If the target's directory does not exist.

        Notes
        -----
        The data go to a temporary file in the same directory, which is
        flushed to disk and then renamed over ``path`` with
        :func:`os.replace`. If anything fails the temporary file is removed,
        so ``path`` is either untouched or complete.
        """
        path = Path(path)
        fmt = _format_of(path, "save")
        directory = path.parent
        if not directory.is_dir():
            raise FileNotFoundError(
                f"cannot save recording to '{path}': directory '{directory}' does not exist"
            )
        return write_atomic(path, self._write_npz if fmt == ".npz" else self._write_csv)

    def _write_npz(self, f):
        np.savez(
            f,
            time=self.time,
            motor=self.motor,
            sensor=self.sensor,
            motor_names=np.array(self.motor_names, dtype=str),
            sensor_names=np.array(self.sensor_names, dtype=str),
            metadata=np.array(json.dumps(self.metadata, allow_nan=False), dtype=str),
        )

    def _write_csv(self, f):
        text = io.TextIOWrapper(f, encoding="utf-8", newline="")
        try:
            writer = csv.writer(text, lineterminator="\n")
            writer.writerow((TIME_COLUMN, *self.motor_names, *self.sensor_names))
            table = np.column_stack((self.time, self.motor, self.sensor))
            for row in table.tolist():
                # repr gives the shortest string that parses back bit-exactly.
                writer.writerow([repr(x) for x in row])
            text.flush()
        finally:
            # Hand the binary file back to save() instead of closing it.
            text.detach()

    @classmethod
    def load(cls, path):
        """Read a recording written in the NPZ or CSV format.

        Parameters
        ----------
        path : str or os.PathLike
            Source file; the suffix (``.npz`` or ``.csv``, any case) picks the
            format described in the module docstring.

        Returns
        -------
        Recording
            For CSV files ``metadata`` is ``{"source": str(path)}``.

        Raises
        ------
        FileNotFoundError
            If ``path`` does not exist.
        ValueError
            If the suffix is unsupported or the file does not follow the
            format; the message names the file and what is wrong.
        """
        path = Path(path)
        fmt = _format_of(path, "load")
        if not path.exists():
            raise FileNotFoundError(f"recording file '{path}' does not exist")
        if path.is_dir():
            raise IsADirectoryError(f"recording file '{path}' is a directory")
        if fmt == ".npz":
            fields_, where = _read_npz(path), f"NPZ file '{path}'"
        else:
            fields_, where = _read_csv(path), f"CSV file '{path}'"
        try:
            return cls(**fields_)
        except ValueError as exc:
            raise ValueError(f"{where}: {exc}") from exc

    # ------------------------------------------------------------------
    # Display
    # ------------------------------------------------------------------

    def plot(self, channels=None, ax=None):
        """Plot channels against time on one axes, with a legend.

        Parameters
        ----------
        channels : list of str, optional
            Channels to plot, in this order; ``None`` plots all of them.
        ax : matplotlib.axes.Axes, optional
            Axes to draw on; by default a new :class:`matplotlib.figure.Figure`
            (not pyplot, so this works without a display) with one axes.

        Returns
        -------
        matplotlib.figure.Figure
            The figure containing the axes.

        Raises
        ------
        ValueError
            If a channel name is unknown.
        """
        names = self.names if channels is None else _name_list("channels", channels)
        columns = [self.channel(name) for name in names]  # validate before drawing
        if ax is None:
            from matplotlib.figure import Figure

            fig = Figure()
            ax = fig.add_subplot()
        else:
            fig = ax.figure
        for name, values in zip(names, columns):
            ax.plot(self.time, values, label=name)
        ax.set_xlabel("time [s]")
        if names:
            ax.legend()
        return fig

    def __repr__(self):
        def short(names):
            if len(names) <= _REPR_MAX_NAMES:
                return ", ".join(names)
            shown = ", ".join(names[: _REPR_MAX_NAMES - 1])
            return f"{shown}, ... (+{len(names) - _REPR_MAX_NAMES + 1} more)"

        n = self.n_samples
        return (
            f"{type(self).__name__}({n} sample{'s' if n != 1 else ''}, "
            f"{float(self.time[0]):g}–{float(self.time[-1]):g} s, "
            f"motors=[{short(self.motor_names)}], sensors=[{short(self.sensor_names)}])"
        )


def load_recording(path):
    """Read a recording from an NPZ or CSV file; same as :meth:`Recording.load`.

    Parameters
    ----------
    path : str or os.PathLike
        Source file, ``.npz`` or ``.csv``.

    Returns
    -------
    Recording
    """
    return Recording.load(path)


# --------------------------------------------------------------------------
# Readers (return constructor keyword arguments; Recording validates the rest)
# --------------------------------------------------------------------------


def _read_npz(path):
    # Open the file ourselves: np.load(path) leaks its file handle when the
    # archive is corrupt.
    with open(path, "rb") as fh:
        return _read_npz_file(fh, f"NPZ file '{path}'")


def _read_npz_file(fh, where):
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
    return out


def _is_blank(row):
    return not row or (len(row) == 1 and not row[0].strip())


def _read_csv(path):
    where = f"CSV file '{path}'"
    rows = []  # (1-based line number, fields)
    try:
        # utf-8-sig: spreadsheet programs often prepend a byte-order mark.
        with open(path, newline="", encoding="utf-8-sig") as f:
            reader = csv.reader(f, strict=True)
            try:
                for row in reader:
                    rows.append((reader.line_num, row))
            except csv.Error as exc:
                raise ValueError(f"{where} line {reader.line_num}: {exc}") from None
    except UnicodeDecodeError as exc:
        raise ValueError(f"{where} is not UTF-8 text ({exc})") from None

    while rows and _is_blank(rows[-1][1]):
        rows.pop()
    if not rows:
        raise ValueError(f"{where} is empty (expected a header row 'time,M_...,...')")
    header_line, header = rows[0]
    if _is_blank(header):
        raise ValueError(f"{where} line {header_line} is blank; it must be the header row")

    columns = [cell.strip() for cell in header]
    first_seen = {}
    for j, name in enumerate(columns):
        if not name:
            raise ValueError(f"{where} header has an empty column name (column {j + 1})")
        if name in first_seen:
            raise ValueError(
                f"{where} header has duplicate column {name!r} (columns {first_seen[name] + 1} and {j + 1})"
            )
        first_seen[name] = j
    if TIME_COLUMN not in first_seen:
        near = [c for c in columns if c.lower() == TIME_COLUMN]
        hint = f" (found {near[0]!r}; the name is case-sensitive)" if near else ""
        raise ValueError(
            f"{where} has no {TIME_COLUMN!r} column in its header{hint}; columns: {', '.join(columns)}"
        )
    time_idx = first_seen[TIME_COLUMN]
    motor_idx = [j for j, c in enumerate(columns) if c.startswith(MOTOR_PREFIX)]
    sensor_idx = [j for j, c in enumerate(columns) if j != time_idx and not c.startswith(MOTOR_PREFIX)]
    if not motor_idx:
        raise ValueError(
            f"{where} has no motor column (a column whose name starts with "
            f"{MOTOR_PREFIX!r}); columns: {', '.join(columns)}"
        )
    if not sensor_idx:
        raise ValueError(
            f"{where} has no sensor column (a column other than 'time' not starting "
            f"with {MOTOR_PREFIX!r}); columns: {', '.join(columns)}"
        )

    data = rows[1:]
    if not data:
        raise ValueError(f"{where} has a header but no data rows")
    n_cols = len(columns)
    values = []
    lines = []
    for line, row in data:
        if _is_blank(row):
            raise ValueError(f"{where} line {line} is blank; blank lines are only allowed at the end")
        if len(row) != n_cols:
            raise ValueError(f"{where} line {line} has {len(row)} fields but the header has {n_cols}")
        parsed = []
        for name, cell in zip(columns, row):
            text = cell.strip()
            try:
                x = float(text)
            except ValueError:
                raise ValueError(f"{where} line {line}, column {name!r}: {text!r} is not a number") from None
            # Checked here, not in Recording, so the message has the line number.
            if not math.isfinite(x):
                raise ValueError(
                    f"{where} line {line}, column {name!r}: non-finite value {text!r} "
                    f"(NaN and infinity are not allowed)"
                )
            parsed.append(x)
        values.append(parsed)
        lines.append(line)

    table = np.array(values, dtype=np.float64)
    time = table[:, time_idx]
    steps = np.flatnonzero(np.diff(time) <= 0.0)
    if steps.size:
        i = int(steps[0])
        raise ValueError(
            f"{where} line {lines[i + 1]}: time {float(time[i + 1])!r} is not greater than "
            f"time {float(time[i])!r} on line {lines[i]} (time must be strictly increasing)"
        )
    return {
        "time": time,
        "motor": table[:, motor_idx],
        "sensor": table[:, sensor_idx],
        "motor_names": [columns[j] for j in motor_idx],
        "sensor_names": [columns[j] for j in sensor_idx],
        "metadata": {"source": str(path)},
    }
