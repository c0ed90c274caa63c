"""Numba kernels: the only package that imports numba.

Numba's on-disk cache (``cache=True``) checks only the stamp of the kernel's own file: a kernel that calls a
function of another file (``streams.next_normal``), reads a registry's code (``physics/drag.py``) or a JIT flag
(``conf.py``) froze them when it compiled, and an edit of those files alone left it running the old code. So the
cache lives in a directory named after a digest of every file the kernels compile from (:data:`KERNEL_SOURCES`):
any edit there compiles afresh. The directory is in the package's ``__pycache__``, where the earlier digests'
directories are removed (one checkout, one set of sources); where that is not writable, or under ``NUMBA_CACHE_DIR``
if set, it is in a directory other installs may share, so nothing there is removed.
"""

import hashlib
import shutil
import tempfile
from pathlib import Path

import numba

from foamcouple.user_cache import user_cache_dir

_PACKAGE = Path(__file__).resolve().parent
_FOAMCOUPLE = _PACKAGE.parents[1]
#: what the kernels compile from: this package, the model registries and formulas, the registry class
KERNEL_SOURCES = ("backends/numba/*.py", "physics/*.py", "registry.py")
_PREFIX = "kernels-"


def source_digest(root: Path = _FOAMCOUPLE, patterns: tuple[str, ...] = KERNEL_SOURCES) -> str:
    """16 hex digits of SHA-256 over the names and contents of the files ``patterns`` match under ``root``."""
    digest = hashlib.sha256()
    for pattern in patterns:
        for path in sorted(root.glob(pattern)):
            digest.update(path.relative_to(root).as_posix().encode() + b"\0" + path.read_bytes() + b"\0")
    return digest.hexdigest()[:16]


def _writable(directory: Path) -> bool:
    try:
        directory.mkdir(parents=True, exist_ok=True)
        tempfile.TemporaryFile(dir=directory).close()
        return True
    except OSError:
        return False


def _cache_parent() -> tuple[Path, bool]:
    """Where the digest directories live, and whether the earlier ones may be removed (module docstring)."""
    if numba.config.CACHE_DIR:
        return Path(numba.config.CACHE_DIR) / "foamcouple", False
    in_tree = _PACKAGE / "__pycache__"
    if _writable(in_tree):
        return in_tree, True
    return user_cache_dir() / "numba", False


def use_kernel_cache() -> Path:
    """Point Numba's cache at the directory of the current sources' digest (made here; in the package's own
    ``__pycache__`` the other digests' removed) and return it. Runs at import, before any kernel is decorated."""
    parent, prune = _cache_parent()
    current = parent / f"{_PREFIX}{source_digest()}"
    if _writable(current) and prune:
        for stale in parent.glob(f"{_PREFIX}*"):
            if stale != current and stale.is_dir():
                shutil.rmtree(stale, ignore_errors=True)
    numba.config.CACHE_DIR = str(current)
    return current


KERNEL_CACHE = use_kernel_cache()


def usable_threads(threads: int) -> int:
    """``threads`` capped to 1..the machine's (what :func:`set_threads` would use); sets nothing."""
    return max(1, min(int(threads), numba.config.NUMBA_NUM_THREADS))


def set_threads(threads: int) -> int:
    """Use ``threads`` Numba threads (capped at the machine's) from now on, process-wide; returns the number in
    use. Called where a run starts (a coupled run, the box, a bench measurement), never at import or when an
    object is built."""
    numba.set_num_threads(usable_threads(threads))
    return numba.get_num_threads()


def thread_count() -> int:
    return numba.get_num_threads()
