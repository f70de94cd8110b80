"""Recordings: sampled motor commands and sensor values, and their NPZ and CSV files.

- :mod:`~reflexlite.recording.record` -- ``Recording``, the validated record, and
  ``load_recording``;
- :mod:`~reflexlite.recording.files` -- the file formats (``npz``, ``csv``), ``save_recording``;
- :mod:`~reflexlite.recording.dataframe` -- a recording as a pandas DataFrame and back.
"""

from .files import FORMATS, save_recording
from .record import Recording, load_recording

__all__ = ["FORMATS", "Recording", "load_recording", "save_recording"]
