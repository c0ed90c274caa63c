"""Where the kernels' on-disk cache lives, and when it is prepared: at a kernel's first compile, not at import.

Where: Numba's own cache (``cache=True``) checks only the stamp of the kernel's own file, so a kernel that calls a
function of another file (``streams.next_normal``), reads a registry's code (``physics/drag.py``) or a JIT flag
(``conf.py``) froze them when it compiled, and an edit of those files alone left it running the old code. So the
cache lives in a directory named after a digest of every file the kernels compile from (:data:`KERNEL_SOURCES`):
any edit there compiles afresh. The directory is in the package's ``__pycache__``, where the earlier digests'
directories are removed (one checkout, one set of sources); where that is not writable, or under ``NUMBA_CACHE_DIR``
if set, it is in a directory other installs may share, so nothing there is removed.

When: Numba 0.68's ``cache=True`` builds the kernel's cache at decoration (``Dispatcher.enable_caching``): its
locator reads ``numba.config.CACHE_DIR`` and makes the directory (``_CacheLocator.ensure_cache_path``) as the module
is imported. So the kernels are decorated without it (:func:`foamcouple.backends.numba.conf.kernel`) and
:func:`cache_on_first_compile` gives each a stand-in that Numba's dispatcher asks first when it compiles a signature
(``Dispatcher.compile`` calls ``load_overload`` before compiling): the stand-in prepares the directory
(:func:`kernel_cache_dir`, once per process) and puts the real cache, a ``FunctionCache`` located in that directory,
in its place. Importing the kernels writes nothing, and ``numba.config`` is never changed (other packages' caches
stay where their users put them).
"""

from __future__ import annotations

import functools
import hashlib
import shutil
import tempfile
from pathlib import Path

import numba
from numba.core.caching import (CompileResultCacheImpl, FunctionCache, NullCache, _CacheLocator,
                                _SourceFileBackedLocatorMixin)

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


@functools.cache
def kernel_cache_dir() -> Path | None:
    """The directory of the current sources' digest, made on the first call of the process (in the package's own
    ``__pycache__`` the other digests' removed); None where none can be written (the kernels then compile in
    memory, as Numba does without a cache)."""
    parent, prune = _cache_parent()
    current = parent / f"{_PREFIX}{source_digest()}"
    if not _writable(current):
        return None
    if prune:
        for stale in parent.glob(f"{_PREFIX}*"):
            if stale != current and stale.is_dir():
                shutil.rmtree(stale, ignore_errors=True)
    return current


class _DigestLocator(_SourceFileBackedLocatorMixin, _CacheLocator):
    """Numba's locator of one kernel file's cache, inside :func:`kernel_cache_dir` (as ``NUMBA_CACHE_DIR``'s
    ``UserProvidedCacheLocator`` lays it out, without reading ``numba.config``)."""

    def __init__(self, py_func, py_file):
        self._py_file = py_file
        self._lineno = py_func.__code__.co_firstlineno
        self._cache_path = str(kernel_cache_dir() / self.get_suitable_cache_subpath(py_file))

    def get_cache_path(self):
        return self._cache_path


class _DigestCacheImpl(CompileResultCacheImpl):
    _locator_classes = [_DigestLocator]


class _DigestCache(FunctionCache):
    _impl_class = _DigestCacheImpl


class _FirstCompile(NullCache):
    """A kernel's cache until it first compiles: then the digest directory is prepared and the real cache (or,
    where none can be written, none) takes its place, and is asked for the signature."""

    def __init__(self, dispatcher) -> None:
        self._dispatcher = dispatcher

    def load_overload(self, sig, target_context):
        cache = NullCache()
        if kernel_cache_dir() is not None:
            try:
                cache = _DigestCache(self._dispatcher.py_func)
            except RuntimeError:  # Numba found no writable place for this file's cache
                pass
        self._dispatcher._cache = cache
        return cache.load_overload(sig, target_context)


def cache_on_first_compile(dispatcher):
    """Give a Numba dispatcher decorated without ``cache=True`` the kernels' on-disk cache, attached when it first
    compiles (module docstring); returns the dispatcher."""
    dispatcher._cache = _FirstCompile(dispatcher)
    return dispatcher
