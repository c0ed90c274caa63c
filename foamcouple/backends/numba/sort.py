"""Counting sort of parcels by cell (PySDM's counting sort), dropping parcels whose cell is < 0.

After a sort the parcels of cell c are the contiguous slots ``cell_start[c] : cell_start[c + 1]``.
"""

import numba
import numpy as np

from foamcouple.backends.numba.conf import JIT_FLAGS, PARALLEL_JIT_FLAGS


@numba.njit(**JIT_FLAGS)
def counting_sort_order(cell, n, n_cells, order, cell_start):
    """Fill ``order`` (the source slot of each sorted slot) and ``cell_start`` (n_cells + 1 offsets);
    return the number of parcels kept (those with cell >= 0), stable within a cell."""
    cell_start[:] = 0
    for i in range(n):
        c = cell[i]
        if c >= 0:
            cell_start[c + 1] += 1
    for c in range(n_cells):
        cell_start[c + 1] += cell_start[c]
    cursor = cell_start[:-1].copy()
    for i in range(n):
        c = cell[i]
        if c >= 0:
            order[cursor[c]] = i
            cursor[c] += 1
    return cell_start[n_cells]


@numba.njit(**PARALLEL_JIT_FLAGS)
def gather_rows(values, order, kept, out):
    """out[:kept] = values[order[:kept]] for 2-D arrays (out is the caller's spare array, swapped in after).
    A copy: the result does not depend on the number of threads."""
    width = values.shape[1]
    for j in numba.prange(kept):
        src = order[j]
        for d in range(width):
            out[j, d] = values[src, d]


@numba.njit(**PARALLEL_JIT_FLAGS)
def gather(values, order, kept, out):
    """out[:kept] = values[order[:kept]] for 1-D arrays."""
    for j in numba.prange(kept):
        out[j] = values[order[j]]


def empty_offsets(n_cells: int) -> np.ndarray:
    return np.zeros(n_cells + 1, dtype=np.int64)
