"""Numba kernels: the only package that imports numba, and the process-wide thread count.

Importing it, or any of its kernel modules, writes nothing: the kernels' on-disk cache is prepared at their first
compile (:mod:`foamcouple.backends.numba.cache`).
"""

import numba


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
