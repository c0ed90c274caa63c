"""Free flight in a periodic cube (no gas, no forces) and the cell index of the box grid."""

import math

import numba

from foamcouple.backends.numba.conf import PARALLEL_JIT_FLAGS


@numba.njit(**PARALLEL_JIT_FLAGS)
def free_flight_periodic(position, velocity, cell, n, dt, length, cells):
    """x += v dt wrapped into [0, length)^3; cell = (iz * cells + iy) * cells + ix (PeriodicBoxMesh)."""
    size = length / cells
    for p in numba.prange(n):
        index = 0
        for d in range(2, -1, -1):
            x = position[p, d] + velocity[p, d] * dt
            x -= length * math.floor(x / length)
            if x >= length or x < 0.0:  # round-off of the wrap
                x = 0.0
            position[p, d] = x
            i = int(x / size)
            if i >= cells:
                i = cells - 1
            index = index * cells + i
        cell[p] = index
