"""The drivers' one door to the compute backend besides the tracker and the collider (issue 31, item 3).

The drivers (the coupled run, the box, the momentum box, the verbs, the scene kinds, the studies, post) never
import :mod:`foamcouple.backends` or numba (``tests/unit/test_architecture.py``): a particle step goes through
:class:`foamcouple.tracker.Tracker`, a collision stage through :class:`foamcouple.collider.Collider`, and the
rest of what they ask of the kernels is here, named for what it does: the process's thread count, set where a
run starts, and the periodic box's free flight and moments, on a :class:`~foamcouple.cloud.Cloud`. A second
backend would be chosen in these three modules, not in the drivers.
"""

from __future__ import annotations

import numpy as np

from foamcouple.backends.numba import set_threads
from foamcouple.backends.numba.moments import SUM_C4, SUM_CXX, SUM_CYY, SUM_CZZ, SUM_ROT, peculiar_moments
from foamcouple.backends.numba.periodic import free_flight_periodic
from foamcouple.cloud import Cloud
from foamcouple.mesh import PeriodicBoxMesh

__all__ = ["SUM_C4", "SUM_CXX", "SUM_CYY", "SUM_CZZ", "SUM_ROT", "mass_moments", "periodic_free_flight",
           "set_threads"]


def mass_moments(cloud: Cloud) -> tuple[float, np.ndarray, np.ndarray]:
    """(total mass, mass-weighted mean velocity, the sums indexed by ``SUM_*``) of the live parcels: one parallel
    reduction, the same for any number of threads (:func:`foamcouple.backends.numba.moments.peculiar_moments`)."""
    return peculiar_moments(cloud.velocity, cloud.omega, cloud.weight, cloud.diameter, cloud.density, cloud.n)


def periodic_free_flight(cloud: Cloud, dt: float, mesh: PeriodicBoxMesh) -> None:
    """The live parcels' free flight over ``dt`` in the periodic box, wrapped, and their cells."""
    free_flight_periodic(cloud.position, cloud.velocity, cloud.cell, cloud.n, dt, mesh.length, mesh.cells,
                         *mesh.flight_grid)
