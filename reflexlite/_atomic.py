"""Atomic file writes: a file is either complete or absent, never half-written.

Every writer in the package (recordings, the CLI's JSON and PNG outputs, the
sweep's run files and tables) goes through :func:`write_atomic`.
"""

from __future__ import annotations

import os
import uuid
from pathlib import Path


def write_atomic(path, write):
    """Write ``path`` through a temporary file in its directory, then rename it into place.

    Parameters
    ----------
    path : path-like
        Target file. An existing file is replaced only once the new one is
        complete; on any failure (KeyboardInterrupt included) it is left
        untouched and the temporary file is removed.
    write : callable
        ``write(f)`` writes the content to the binary file object ``f``.

    Returns
    -------
    pathlib.Path
    """
    path = Path(path)
    # os.open with 0o666 (not mkstemp's 0o600) so the file gets the usual
    # umask-based permissions; O_EXCL makes the random name safe.
    tmp = path.parent / f".{path.name}.{uuid.uuid4().hex}.tmp"
    flags = os.O_WRONLY | os.O_CREAT | os.O_EXCL | getattr(os, "O_BINARY", 0)
    fd = os.open(tmp, flags, 0o666)
    try:
        with open(fd, "wb") as f:
            write(f)
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, path)
    except BaseException:
        try:
            os.unlink(tmp)
        except FileNotFoundError:
            pass
        raise
    return path


def write_text_atomic(path, text):
    """:func:`write_atomic` for a string, encoded as UTF-8 with the newlines as given."""
    data = text.encode("utf-8")
    return write_atomic(path, lambda f: f.write(data))
