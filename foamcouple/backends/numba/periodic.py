"""Free flight in a periodic cube (no gas, no forces) and the cell index of the box grid."""

import math

import numba

from foamcouple.backends.numba.conf import JIT_FLAGS, PARALLEL_JIT_FLAGS


@numba.njit(**JIT_FLAGS, inline="always")
def _wrapped(x, length, size, cells):
    """(x wrapped into [0, length), its cell index along that axis), without branches: the three axes written out
    with selects instead of a loop over them with ifs run ~20 % faster, with the same arithmetic (positions and
    cells bitwise unchanged)."""
    x -= length * math.floor(x / length)
    x = x if (x < length and x >= 0.0) else 0.0  # round-off of the wrap
    return x, min(int(x / size), cells - 1)


@numba.njit(**PARALLEL_JIT_FLAGS)
def free_flight_periodic(position, velocity, cell, n, dt, length, cells):
    """x += v dt wrapped into [0, length)^3; cell = (iz * cells + iy) * cells + ix (PeriodicBoxMesh)."""
    size = length / cells
    for p in numba.prange(n):
        x, ix = _wrapped(position[p, 0] + velocity[p, 0] * dt, length, size, cells)
        y, iy = _wrapped(position[p, 1] + velocity[p, 1] * dt, length, size, cells)
        z, iz = _wrapped(position[p, 2] + velocity[p, 2] * dt, length, size, cells)
        position[p, 0], position[p, 1], position[p, 2] = x, y, z
        cell[p] = (iz * cells + iy) * cells + ix
