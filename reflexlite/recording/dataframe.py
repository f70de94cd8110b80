"""Recordings as pandas DataFrames (pandas is optional: ``pip install "reflexlite[dataframe]"``).

:meth:`Recording.to_dataframe <reflexlite.recording.record.Recording.to_dataframe>`
gives one column per channel after ``time``, in the CSV format's order, with
the units in ``df.attrs["units"]`` (``{"time": "s", "F_RQ": "N", ...}``) and
the metadata in ``df.attrs["metadata"]``.
:meth:`Recording.from_dataframe <reflexlite.recording.record.Recording.from_dataframe>`
reads a frame by the CSV format's rules: one ``time`` column (or an index
named ``time``), motor columns named ``M_...``, every other column a sensor.
"""

from __future__ import annotations

import numpy as np

from ._checks import MOTOR_PREFIX, TIME_COLUMN

# Every bad input raises ValueError, even a wrong type (the package's convention).
# ruff: noqa: TRY004

__all__ = ["dataframe_fields", "to_dataframe"]


def _pandas():
    try:
        import pandas
    except ImportError:
        raise ImportError("Recording.to_dataframe/from_dataframe need pandas: "
                          'pip install "reflexlite[dataframe]"') from None
    return pandas


def to_dataframe(recording):
    """``recording`` as a :class:`pandas.DataFrame` (see the module docstring).

    Parameters
    ----------
    recording : Recording
        The recording.

    Returns
    -------
    pandas.DataFrame
        One column per channel after the ``time`` column; units and metadata
        in ``attrs``.
    """
    pd = _pandas()
    columns = {TIME_COLUMN: recording.time}
    columns.update((name, recording.motor[:, j]) for j, name in enumerate(recording.motor_names))
    columns.update((name, recording.sensor[:, j]) for j, name in enumerate(recording.sensor_names))
    df = pd.DataFrame({name: np.array(values) for name, values in columns.items()})
    df.attrs["units"] = {TIME_COLUMN: "s", **recording.units}
    df.attrs["metadata"] = dict(recording.metadata)
    return df


def _column(df, name):
    series = df[name]
    if series.dtype.kind not in "biuf" and str(series.dtype) not in ("Int64", "Float64", "boolean") \
            and not str(series.dtype).startswith(("Int", "UInt", "Float")):
        raise ValueError(f"DataFrame column {name!r} must be numeric, got dtype {series.dtype}")
    return series.to_numpy(dtype=np.float64, na_value=np.nan)


def dataframe_fields(df, *, units=None, metadata=None):
    """The fields of a recording read from a DataFrame (the module docstring's rules).

    What :meth:`Recording.from_dataframe <reflexlite.recording.record.Recording.from_dataframe>`
    constructs its recording from.

    Parameters
    ----------
    df : pandas.DataFrame
        The table: a ``time`` column (or index), then the channels.
    units : dict, optional
        ``{channel: unit}``; default ``df.attrs["units"]`` (if any).
    metadata : dict, optional
        Default ``df.attrs["metadata"]`` (if any).

    Returns
    -------
    dict
        The constructor's arguments: ``time``, ``motor``, ``sensor``,
        ``motor_names``, ``sensor_names``, ``metadata``, ``units``.

    Raises
    ------
    ValueError
        No ``time`` column or index, a column name that is not a string, or
        a non-numeric column (the message names the column).
    """
    pd = _pandas()
    if not isinstance(df, pd.DataFrame):
        raise ValueError(f"df must be a pandas DataFrame, got {type(df).__name__}")
    names = list(df.columns)
    for name in names:
        if not isinstance(name, str):
            raise ValueError(f"DataFrame column names must be strings, got {name!r} "
                             f"(a MultiIndex or numbered columns?)")
    if TIME_COLUMN in names:
        time = _column(df, TIME_COLUMN)
    elif df.index.name == TIME_COLUMN:
        time = df.index.to_numpy(dtype=np.float64)
    else:
        raise ValueError(f"DataFrame has no {TIME_COLUMN!r} column (nor an index named {TIME_COLUMN!r}); "
                         f"columns: {', '.join(names)}")
    motors = [n for n in names if n.startswith(MOTOR_PREFIX)]
    sensors = [n for n in names if n != TIME_COLUMN and not n.startswith(MOTOR_PREFIX)]
    if not motors or not sensors:
        kind = "motor column (a name starting with 'M_')" if not motors else "sensor column"
        raise ValueError(f"DataFrame has no {kind}; columns: {', '.join(names)}")
    n = len(df)
    motor = np.column_stack([_column(df, m) for m in motors]) if n else np.zeros((0, len(motors)))
    sensor = np.column_stack([_column(df, s) for s in sensors]) if n else np.zeros((0, len(sensors)))
    units = dict(df.attrs.get("units", {})) if units is None else units
    metadata = dict(df.attrs.get("metadata", {})) if metadata is None else metadata
    return {"time": time, "motor": motor, "sensor": sensor, "motor_names": motors, "sensor_names": sensors,
            "metadata": metadata, "units": units}
