"""Counting sort of parcels by cell (PySDM's counting sort), dropping parcels whose cell is < 0.

:func:`counting_sort_order` alone indexes the parcels by cell: the parcels of cell c are the slots
``order[cell_start[c] : cell_start[c + 1]]``, in slot order. A sort then gathers every array in that order, after
which the parcels of cell c are the contiguous slots ``cell_start[c] : cell_start[c + 1]`` (and the order is the
identity).

Both passes of the counting sort run in parallel over fixed slices of the slots and give the serial sort's order
exactly (stable within a cell, the same for any number of threads): each slice counts its parcels per cell, a
prefix over (cell, slice) gives every slice its own cursor in each cell, and each slice scatters its parcels in
order. The gather then moves the carried arrays one at a time, each in one parallel pass over the sorted slots.
"""

import numba
import numpy as np

from foamcouple.backends.numba.conf import kernel


@kernel(parallel=True)
def counting_sort_order(cell, n, n_cells, order, cell_start, slices):
    """Fill ``order`` (the source slot of each sorted slot) and ``cell_start`` (n_cells + 1 offsets) using
    ``slices`` slices of the slots; return the number of parcels kept (those with cell >= 0)."""
    counts = np.zeros((slices, n_cells), dtype=np.int64)
    for s in numba.prange(slices):
        for i in range(s * n // slices, (s + 1) * n // slices):
            c = cell[i]
            if c >= 0:
                counts[s, c] += 1
    total = 0
    for c in range(n_cells):  # serial prefix over (cell, slice): n_cells x slices, small beside n
        cell_start[c] = total
        for s in range(slices):
            here = counts[s, c]
            counts[s, c] = total
            total += here
    cell_start[n_cells] = total
    for s in numba.prange(slices):
        for i in range(s * n // slices, (s + 1) * n // slices):
            c = cell[i]
            if c >= 0:
                order[counts[s, c]] = i
                counts[s, c] += 1
    return total


@kernel(parallel=True)
def gather_parcels(vectors, vector_spares, scalars, scalar_spares, ident, ident_spare, order, kept):
    """spare[j] = source[order[j]] for j < kept, for every array of the tuples ``vectors`` ((capacity, 3)
    float64) and ``scalars`` (float64) and for ``ident`` (the caller swaps the spares in). One array at a time, each
    a parallel loop over the sorted slots: one source read near its order and one spare written in sequence stream
    through memory, where a single pass moving every array per slot indexed the tuples element by element (the
    riser's sort at 1e6 parcels, 148 B each: 45-49 -> 39-44 ns per parcel, 1 thread; bench/RESULTS.md). A copy:
    the result does not depend on the number of threads."""
    for a in range(len(vectors)):
        source = vectors[a]
        out = vector_spares[a]
        for j in numba.prange(kept):
            src = order[j]
            out[j, 0] = source[src, 0]
            out[j, 1] = source[src, 1]
            out[j, 2] = source[src, 2]
    for a in range(len(scalars)):
        source = scalars[a]
        out = scalar_spares[a]
        for j in numba.prange(kept):
            out[j] = source[order[j]]
    for j in numba.prange(kept):
        ident_spare[j] = ident[order[j]]


@kernel(parallel=True)
def fill_sorted(cell, members, cell_start, n_cells):
    """cell[j] = c and members[j] = j on the sorted slots of every cell (written from the offsets: nothing to
    gather; after the gather slot j holds the j-th parcel of the order)."""
    for c in numba.prange(n_cells):
        for j in range(cell_start[c], cell_start[c + 1]):
            cell[j] = c
            members[j] = j


def empty_offsets(n_cells: int) -> np.ndarray:
    return np.zeros(n_cells + 1, dtype=np.int64)
