"""The gas field the particle tracker reads: per-cell values on the structured (r, z) index.

Arrays are indexed by OpenFOAM cell id (``iz * nr + ir``, see :mod:`foamcouple.mesh`). The move kernel
interpolates them to the parcel (``particles.gas_interpolation``, :mod:`foamcouple.backends.numba.move`). The
velocity is axisymmetric without swirl: at a parcel at (x, y, z) it is (u_r x/r, u_r y/r, u_z).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from foamcouple.mesh import AxisymmetricMesh


@dataclass(frozen=True)
class GasField:
    mesh: AxisymmetricMesh
    u_r: np.ndarray  # radial velocity [m/s]
    u_z: np.ndarray  # axial velocity [m/s]
    k: np.ndarray  # turbulent kinetic energy [m^2/s^2]
    epsilon: np.ndarray  # dissipation rate [m^2/s^3]
    nut: np.ndarray  # turbulent viscosity [m^2/s]
    density: float  # [kg/m^3]
    viscosity: float  # dynamic [Pa s]

    @classmethod
    def uniform(cls, mesh: AxisymmetricMesh, *, u_z: float = 0.0, k: float = 0.0, epsilon: float = 1.0,
                density: float = 1.2, viscosity: float = 1.8e-5) -> "GasField":
        """A uniform field, for tests and for tracking without OpenFOAM."""
        n = mesh.n_cells
        nut = 0.09 * k**2 / epsilon if epsilon > 0 else 0.0
        return cls(mesh, np.zeros(n), np.full(n, u_z), np.full(n, k), np.full(n, epsilon), np.full(n, nut),
                   density, viscosity)

    def __post_init__(self) -> None:
        for name in ("u_r", "u_z", "k", "epsilon", "nut"):
            values = getattr(self, name)
            if values.shape != (self.mesh.n_cells,):
                raise ValueError(f"GasField.{name} has shape {values.shape}, expected ({self.mesh.n_cells},)")
