"""Mass-weighted velocity and spin moments of a cloud (the box's statistics), as parallel Numba reductions.

Replaces numpy's ``mass @ v`` products in the stepping loop: those call BLAS, whose own thread pool then
spun a second core in a "1-thread" run (issue 13). The sums run over ``CHUNKS`` fixed slices of the
parcels (each summed in order, the slices added in order), so the result is the same for any number of
threads.
"""

import math

import numba
import numpy as np

from foamcouple.backends.numba.conf import kernel

CHUNKS = 64
# columns of the second-pass sums
(SUM_CXX, SUM_CYY, SUM_CZZ, SUM_C4, SUM_ROT) = range(5)


@kernel(inline="always")
def _mass(weight, diameter, density, p):
    """Real mass of parcel p: W rho pi d^3/6 [kg]."""
    d = diameter[p]
    return weight[p] * density[p] * math.pi * d * d * d / 6.0


@kernel(inline="always")
def _chunk(n, k):
    return n * k // CHUNKS, n * (k + 1) // CHUNKS


@kernel(parallel=True)
def peculiar_moments(velocity, omega, weight, diameter, density, n):
    """Sums over the first n parcels, m = W rho pi d^3/6 and c = v - <v>_m:
    (M = sum m, <v>_m (3,), [sum m c_x^2, sum m c_y^2, sum m c_z^2, sum m |c|^4, sum m (d^2/10) |omega|^2]).
    Two passes: the mass-weighted mean first, then the central moments about it (no cancellation)."""
    first = np.zeros((CHUNKS, 4))
    for k in numba.prange(CHUNKS):
        lo, hi = _chunk(n, k)
        for p in range(lo, hi):
            m = _mass(weight, diameter, density, p)
            first[k, 0] += m
            for a in range(3):
                first[k, 1 + a] += m * velocity[p, a]
    total = np.zeros(4)
    for k in range(CHUNKS):
        total += first[k]
    mass = total[0]
    mean = total[1:] / mass if mass > 0.0 else np.zeros(3)
    second = np.zeros((CHUNKS, 5))
    for k in numba.prange(CHUNKS):
        lo, hi = _chunk(n, k)
        for p in range(lo, hi):
            m = _mass(weight, diameter, density, p)
            cx = velocity[p, 0] - mean[0]
            cy = velocity[p, 1] - mean[1]
            cz = velocity[p, 2] - mean[2]
            c2 = cx * cx + cy * cy + cz * cz
            d = diameter[p]
            w2 = omega[p, 0] * omega[p, 0] + omega[p, 1] * omega[p, 1] + omega[p, 2] * omega[p, 2]
            second[k, SUM_CXX] += m * cx * cx
            second[k, SUM_CYY] += m * cy * cy
            second[k, SUM_CZZ] += m * cz * cz
            second[k, SUM_C4] += m * c2 * c2
            second[k, SUM_ROT] += m * 0.1 * d * d * w2
    sums = np.zeros(5)
    for k in range(CHUNKS):
        sums += second[k]
    return mass, mean, sums
