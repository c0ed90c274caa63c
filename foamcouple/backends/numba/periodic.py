"""Free flight in a periodic cube (no gas, no forces) and the cell index of the box grid.

Each axis: x wrapped into [0, length) by x - length floor(x/length) (round-off that lands on length or below 0
taken as 0), and its cell index int(x/size), size = length/cells, capped at cells - 1. Both are computed to the
bit without a division (six per parcel: 20.7 against 12.3 ns per parcel with none, 106 480 parcels, 1 thread, CPU
time, the best of 200 interleaved batches; bench/RESULTS.md): the mesh's ``PeriodicBoxMesh.flight_grid`` gives the
least float x below which floor(x/length) is 0 (a position still in the box, the common case, is kept as it is)
and the least float x from which int(x/size) reaches each index, so the index int(x cells/length), off by at most
one near a face, is corrected by comparing x with those faces.
"""

import math

import numba

from foamcouple.backends.numba.conf import kernel


@kernel(inline="always")
def _wrapped(x, length, wrap_limit, per_length, faces, cells):
    """(x wrapped into [0, length), its cell index along that axis), equal to the bit to x - length floor(x/length)
    (0 where round-off leaves it outside [0, length)) and min(int(x/size), cells - 1) (module docstring)."""
    if not (x >= 0.0 and x < wrap_limit):  # else floor(x/length) is 0 and x - length 0 is x (-0 too: floor is an int)
        x -= length * math.floor(x / length)
        x = x if (x < length and x >= 0.0) else 0.0  # round-off of the wrap
    i = min(int(x * per_length), cells - 1)  # within one of the index: x cells/length and x/size differ by ulps
    if x < faces[i]:
        i -= 1
    elif x >= faces[i + 1]:
        i += 1
    return x, i


@kernel(parallel=True)
def free_flight_periodic(position, velocity, cell, n, dt, length, cells, wrap_limit, faces):
    """x += v dt wrapped into [0, length)^3; cell = (iz * cells + iy) * cells + ix (PeriodicBoxMesh);
    ``wrap_limit`` and ``faces``: ``PeriodicBoxMesh(length, cells).flight_grid``."""
    per_length = cells / length
    for p in numba.prange(n):
        x, ix = _wrapped(position[p, 0] + velocity[p, 0] * dt, length, wrap_limit, per_length, faces, cells)
        y, iy = _wrapped(position[p, 1] + velocity[p, 1] * dt, length, wrap_limit, per_length, faces, cells)
        z, iz = _wrapped(position[p, 2] + velocity[p, 2] * dt, length, wrap_limit, per_length, faces, cells)
        position[p, 0], position[p, 1], position[p, 2] = x, y, z
        cell[p] = (iz * cells + iy) * cells + ix
