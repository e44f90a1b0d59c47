"""Package version (single source: pyproject.toml's [project] version)."""

from importlib.metadata import PackageNotFoundError, version

try:
    __version__ = version("deltagas")
except PackageNotFoundError:  # pragma: no cover - running from a source tree without installation
    __version__ = "0.1.0+unknown"
