"""Atomic output: results are written to a temporary file in the target folder and renamed into place,
so that an interrupted run never leaves a truncated file; every record carries its parameters and the
package version.  The file ends with the permissions a plain ``open(path, "w")`` would give (0666 less
the user's umask), so that results on a shared file system are readable by collaborators."""

from __future__ import annotations

import csv
import io
import json
import os
import platform
import tempfile
import threading
import time
from contextlib import contextmanager
from pathlib import Path

from ._results import jsonable
from ._version import __version__


_UMASK_LOCK = threading.Lock()


def current_umask() -> int:
    """The process's umask (read from /proc on Linux; elsewhere set and restored under a lock)."""
    try:
        with open("/proc/self/status") as fh:
            for line in fh:
                if line.startswith("Umask:"):
                    return int(line.split()[1], 8)
    except OSError:
        pass
    with _UMASK_LOCK:
        mask = os.umask(0o022)
        os.umask(mask)
    return mask


def default_file_mode() -> int:
    """The mode ``open(path, "w")`` gives a new file: 0o666 without the bits of the umask."""
    return 0o666 & ~current_umask()


@contextmanager
def atomic_path(path, suffix: str | None = None):
    """Yield a temporary path next to ``path``; on success it is renamed onto ``path`` (atomic on POSIX)
    with the mode of :func:`default_file_mode` (the temporary file itself is private while it is written)."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=suffix or path.suffix)
    os.close(fd)
    try:
        yield Path(tmp)
        os.chmod(tmp, default_file_mode())
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise


def atomic_write_text(path, text: str) -> Path:
    with atomic_path(path) as tmp:
        tmp.write_text(text)
    return Path(path)


def pyplot():
    """matplotlib.pyplot on the non-interactive Agg backend (figures are only ever written to files)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def save_figure(fig, path, formats=None, dpi=150, close=True) -> list[Path]:
    """Write ``fig`` atomically.  With ``formats`` (e.g. ``("png", "pdf")``), ``path`` is a folder/name
    stem and one file per format is written; without, the format is the suffix of ``path``.  Returns the
    files written."""
    path = Path(path)
    targets = [path.with_name(f"{path.name}.{fmt}") for fmt in formats] if formats else [path]
    for target in targets:
        with atomic_path(target) as tmp:
            fig.savefig(tmp, format=target.suffix.lstrip(".") or "png", dpi=dpi)
    if close:
        pyplot().close(fig)
    return targets


def write_json(path, obj) -> Path:
    return atomic_write_text(path, json.dumps(jsonable(obj), indent=2) + "\n")


def write_csv(path, header, rows) -> Path:
    buf = io.StringIO()
    w = csv.writer(buf)
    w.writerow(header)
    for r in rows:
        w.writerow([f"{v:.12g}" if isinstance(v, float) else v for v in r])
    return atomic_write_text(path, buf.getvalue())


def run_record(command: str, parameters: dict, **extra) -> dict:
    """Provenance of a run: command, parameters, package version, platform, time."""
    return {
        "command": command,
        "parameters": jsonable(parameters),
        "version": __version__,
        "python": platform.python_version(),
        "platform": platform.platform(),
        "time": time.strftime("%Y-%m-%dT%H:%M:%S%z"),
        **jsonable(extra),
    }
