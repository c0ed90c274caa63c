"""Numba kernels: the only package that imports numba."""

import numba


def set_threads(threads: int) -> int:
    """Use ``threads`` Numba threads (capped at the machine's); returns the number in use."""
    numba.set_num_threads(max(1, min(int(threads), numba.config.NUMBA_NUM_THREADS)))
    return numba.get_num_threads()


def thread_count() -> int:
    return numba.get_num_threads()
