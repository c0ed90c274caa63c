"""The user's cache directory for foamcouple: ``$XDG_CACHE_HOME/foamcouple``, else ``~/.cache/foamcouple``.

Where a plain install (no source checkout, or a package directory it may not write) keeps what it builds: the
OpenFOAM library (:mod:`foamcouple.foam.library`) and the Numba kernels' cache
(:mod:`foamcouple.backends.numba.cache`).
A relative ``$XDG_CACHE_HOME`` is ignored, as the XDG Base Directory specification says.
"""

from __future__ import annotations

import os
from pathlib import Path


def user_cache_dir() -> Path:
    xdg = os.environ.get("XDG_CACHE_HOME")
    base = Path(xdg) if xdg and Path(xdg).is_absolute() else Path.home() / ".cache"
    return base / "foamcouple"
