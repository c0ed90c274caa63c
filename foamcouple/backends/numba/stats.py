"""Per-cell time-averaged parcel statistics: one sample adds each resident parcel's contribution.

``sums`` has one row per cell and the columns below; every term is weighted by the parcel's weight W
(real particles) and by the sample's duration dt, so a window of samples divided by its length and the
ring volume gives time averages per unit volume. Velocities are in the local cylindrical basis
(r, theta, z) so that the ring average of an axisymmetric flow is meaningful.
"""

import math

import numba

from foamcouple.backends.numba.conf import JIT_FLAGS

# columns of ``sums``
NUMBER, VOLUME, MASS, MOMENTUM_R, MOMENTUM_T, MOMENTUM_Z, ENERGY = range(7)  # ENERGY = sum W m |v|^2 dt
N_COLUMNS = 7


@numba.njit(**JIT_FLAGS)
def accumulate(n, position, velocity, weight, diameter, density, cell, dt, sums):
    """Add one sample of duration dt of parcels [0, n) with cell >= 0 to ``sums`` (n_cells, N_COLUMNS)."""
    for i in range(n):
        c = cell[i]
        if c < 0:
            continue
        x, y = position[i, 0], position[i, 1]
        r = math.sqrt(x * x + y * y)
        if r > 0.0:
            cx, sx = x / r, y / r
        else:
            cx, sx = 1.0, 0.0
        vx, vy, vz = velocity[i, 0], velocity[i, 1], velocity[i, 2]
        d = diameter[i]
        volume = math.pi * d * d * d / 6.0
        w = weight[i] * dt
        m = w * density[i] * volume
        sums[c, NUMBER] += w
        sums[c, VOLUME] += w * volume
        sums[c, MASS] += m
        sums[c, MOMENTUM_R] += m * (vx * cx + vy * sx)
        sums[c, MOMENTUM_T] += m * (vy * cx - vx * sx)
        sums[c, MOMENTUM_Z] += m * vz
        sums[c, ENERGY] += m * (vx * vx + vy * vy + vz * vz)
