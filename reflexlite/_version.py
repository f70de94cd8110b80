"""The package's version, read once from its installed metadata (``pyproject.toml`` is the source)."""

from importlib.metadata import PackageNotFoundError, version

try:
    __version__ = version("reflexlite")
except PackageNotFoundError:  # pragma: no cover - a source tree that is not installed
    __version__ = "0+unknown"
