"""Atomic file writes: write a temp file in the same directory, fsync, then rename over the target.

The final file has the mode an ordinary ``open(path, "w")`` would give it: the existing file's mode when
it replaces one, else ``0666 & ~umask`` (``mkstemp``'s 0600 would make every case file private, whatever
the user's umask says).
"""

from __future__ import annotations

import errno
import json
import os
import stat
import tempfile
from pathlib import Path
from typing import Any


def current_umask() -> int:
    """The process umask, read without changing it where Linux allows (``/proc/self/status``)."""
    try:
        with open("/proc/self/status") as handle:
            for line in handle:
                if line.startswith("Umask:"):
                    return int(line.split()[1], 8)
    except (OSError, ValueError, IndexError):
        pass
    mask = os.umask(0o022)
    os.umask(mask)
    return mask


def default_file_mode() -> int:
    return 0o666 & ~current_umask()


def default_dir_mode() -> int:
    return 0o777 & ~current_umask()


def write_bytes(path: str | Path, data: bytes) -> None:
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    try:
        mode = stat.S_IMODE(os.stat(path).st_mode)
    except OSError:
        mode = default_file_mode()
    # a short temp name: path.name may be close to NAME_MAX already
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name[:32]}.", suffix=".tmp", dir=path.parent)
    try:
        with os.fdopen(fd, "wb") as handle:
            handle.write(data)
            handle.flush()
            os.fchmod(handle.fileno(), mode)
            os.fsync(handle.fileno())
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def write_text(path: str | Path, text: str) -> None:
    write_bytes(path, text.encode())


def write_json(path: str | Path, data: Any) -> None:
    write_text(path, json.dumps(data, indent=2, sort_keys=True) + "\n")


def make_dirs(path: str | Path) -> list[Path]:
    """``mkdir -p path`` (umask modes) that returns the directories it created, innermost first, for
    :func:`remove_empty_dirs`; on a failure it removes them again and raises (``NotADirectoryError`` naming the
    ancestor that is not a directory)."""
    missing = []
    probe = Path(path).absolute()
    while not probe.exists():
        missing.append(probe)
        probe = probe.parent
    if not probe.is_dir():
        raise NotADirectoryError(errno.ENOTDIR, os.strerror(errno.ENOTDIR), str(probe))
    try:
        for directory in reversed(missing):
            directory.mkdir()
    except OSError:
        remove_empty_dirs(missing)
        raise
    return missing


def remove_empty_dirs(created: list[Path]) -> None:
    """Remove the directories :func:`make_dirs` created (innermost first), each only while it is empty."""
    for directory in created:
        try:
            directory.rmdir()
        except OSError:
            pass
