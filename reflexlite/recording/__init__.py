"""Recordings: sampled motor commands and sensor values, and their NPZ and CSV files.

- :mod:`~reflexlite.recording.record` -- :class:`Recording`, the validated record;
- :mod:`~reflexlite.recording.files` -- :func:`load_recording`, :func:`save_recording` and the
  file formats (``npz``, ``csv``);
- :mod:`~reflexlite.recording.dataframe` -- a recording as a pandas DataFrame and back.
"""

from .files import FORMATS, load_recording, save_recording
from .record import Recording

__all__ = ["FORMATS", "Recording", "load_recording", "save_recording"]
