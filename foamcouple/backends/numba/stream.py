"""STREAM kernels (McCalpin 1995, "Memory bandwidth and machine balance"): copy ``b = a`` and triad
``a = b + s c`` over arrays much larger than the caches, threaded over ``numba.prange`` chunks.

STREAM's convention for the bytes counted: copy moves 16 bytes per element (one read, one write),
triad 24 (two reads, one write); write-allocate traffic is not counted. ``bench/stream.py`` times them.
"""

import numba

from foamcouple.backends.numba.conf import kernel

COPY_BYTES_PER_ELEMENT = 16
TRIAD_BYTES_PER_ELEMENT = 24


@kernel(parallel=True)
def copy(a, b, chunks):
    """b[:] = a[:], split into ``chunks`` contiguous ranges run in parallel."""
    n = a.shape[0]
    for j in numba.prange(chunks):
        for i in range(j * n // chunks, (j + 1) * n // chunks):
            b[i] = a[i]


@kernel(parallel=True)
def triad(a, b, c, scalar, chunks):
    """a[:] = b[:] + scalar * c[:], split into ``chunks`` contiguous ranges run in parallel."""
    n = a.shape[0]
    for j in numba.prange(chunks):
        for i in range(j * n // chunks, (j + 1) * n // chunks):
            a[i] = b[i] + scalar * c[i]
