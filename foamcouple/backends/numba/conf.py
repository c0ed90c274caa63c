"""The one dict of JIT flags for every Numba kernel (PySDM's ``impl_numba/conf.py``), and the decorator that
applies them.

``error_model='numpy'`` lets a division by zero give inf/nan (which the callers check) instead of raising inside a
kernel; ``fastmath`` stays off so the analytic tests hold to round-off. The compiled kernels are kept on disk so a
second run starts tracking at once, but not through ``cache=True``, which makes its directory when a kernel is
decorated: :func:`kernel` attaches the cache at the kernel's first compile (:mod:`foamcouple.backends.numba.cache`).
"""

import numba

from foamcouple.backends.numba.cache import cache_on_first_compile

JIT_FLAGS = dict(nogil=True, fastmath=False, error_model="numpy", boundscheck=False)


def kernel(function=None, /, **options):
    """``numba.njit`` with :data:`JIT_FLAGS` and ``options`` (``inline="always"``, ``parallel=True``), cached on
    disk from its first compile on; ``@kernel`` or ``@kernel(**options)``."""

    def decorate(function):
        return cache_on_first_compile(numba.njit(**JIT_FLAGS, **options)(function))

    return decorate if function is None else decorate(function)
