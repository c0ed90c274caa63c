"""The structured (r, z) index of the axisymmetric wedge mesh, and the periodic box grid.

The riser/pipe mesh is one blockMesh block: direction 1 radial (``cells_radial``, geometric grading),
direction 2 axial (``cells_axial``, uniform), direction 3 the one-cell wedge. blockMesh numbers cells
with direction 1 fastest, so OpenFOAM's cell ``id = iz * nr + ir``.

A particle's cell is the full annular ring of its wedge cell (DESIGN §3):
``V_ring = V_wedge * 2 pi / theta``, with the wedge cell a prism of flat (chord) faces,
``V_wedge = dz (r_o^2 - r_i^2) sin(theta) / 2``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cached_property

import numpy as np


def _least_reaching(quotient: float, divisor: float, start: float) -> float:
    """The least float x >= 0 with fl(x/divisor) >= quotient, searched from ``start`` (within a few ulps of it):
    fl(x/divisor) does not decrease with x."""
    x = start
    while x > 0.0 and np.nextafter(x, 0.0) / divisor >= quotient:
        x = float(np.nextafter(x, 0.0))
    while x / divisor < quotient:
        x = float(np.nextafter(x, math.inf))
    return x


def graded_faces(length: float, n: int, expansion_ratio: float) -> np.ndarray:
    """Face positions 0..length of ``n`` cells whose sizes grow geometrically from the first to the last
    cell by ``expansion_ratio`` (blockMesh's simpleGrading: last cell / first cell)."""
    if n == 1 or abs(expansion_ratio - 1.0) < 1e-12:
        return np.linspace(0.0, length, n + 1)
    growth = expansion_ratio ** (1.0 / (n - 1))
    sizes = growth ** np.arange(n)
    faces = np.concatenate(([0.0], np.cumsum(sizes)))
    return length * faces / faces[-1]


@dataclass(frozen=True)
class AxisymmetricMesh:
    """Structured (r, z) cells of a wedge mesh; arrays are indexed by OpenFOAM cell id."""

    radius: float
    length: float
    cells_radial: int
    cells_axial: int
    radial_grading: float
    wedge_angle_deg: float

    @classmethod
    def from_geometry(cls, geometry) -> "AxisymmetricMesh":
        return cls(
            radius=0.5 * geometry.diameter,
            length=geometry.length,
            cells_radial=geometry.cells_radial,
            cells_axial=geometry.cells_axial,
            radial_grading=geometry.radial_grading,
            wedge_angle_deg=geometry.wedge_angle,
        )

    @property
    def n_cells(self) -> int:
        return self.cells_radial * self.cells_axial

    @property
    def r_faces(self) -> np.ndarray:
        return graded_faces(self.radius, self.cells_radial, self.radial_grading)

    @property
    def z_faces(self) -> np.ndarray:
        return np.linspace(0.0, self.length, self.cells_axial + 1)

    @property
    def wedge_angle(self) -> float:
        """Opening angle in radians."""
        return math.radians(self.wedge_angle_deg)

    @property
    def growth(self) -> float:
        """Ratio of neighbouring radial cell sizes (1 for uniform)."""
        n = self.cells_radial
        return 1.0 if n == 1 else self.radial_grading ** (1.0 / (n - 1))

    @property
    def first_radial_size(self) -> float:
        return float(self.r_faces[1])

    def cell_id(self, ir: np.ndarray | int, iz: np.ndarray | int):
        return iz * self.cells_radial + ir

    def ring_indices(self) -> tuple[np.ndarray, np.ndarray]:
        """(ir, iz) of every cell in OpenFOAM order."""
        ids = np.arange(self.n_cells)
        return ids % self.cells_radial, ids // self.cells_radial

    def wedge_volumes(self) -> np.ndarray:
        r, z = self.r_faces, self.z_faces
        annulus = np.diff(r**2) * 0.5 * math.sin(self.wedge_angle)
        return (np.diff(z)[:, None] * annulus[None, :]).ravel()

    def ring_volumes(self) -> np.ndarray:
        return self.wedge_volumes() * (2.0 * math.pi / self.wedge_angle)

    def cell_centres_rz(self) -> tuple[np.ndarray, np.ndarray]:
        """Radial and axial position of the ring-cell centres (mid-radius, mid-height)."""
        r, z = self.r_faces, self.z_faces
        ir, iz = self.ring_indices()
        return 0.5 * (r[ir] + r[ir + 1]), 0.5 * (z[iz] + z[iz + 1])

    def locate(self, r: np.ndarray, z: np.ndarray) -> np.ndarray:
        """Cell id of points (r, z) by O(1) arithmetic; -1 outside. Reference for the Numba kernel."""
        g = self.growth
        if abs(g - 1.0) < 1e-12:
            ir = np.floor(r / self.first_radial_size)
        else:
            ir = np.floor(np.log1p(r / self.first_radial_size * (g - 1.0)) / math.log(g))
        faces = self.r_faces
        ir = np.clip(ir.astype(np.int64), 0, self.cells_radial - 1)
        ir = ir - (r < faces[ir]) + (r >= faces[ir + 1])  # round-off at a face
        iz = np.floor(z / (self.length / self.cells_axial)).astype(np.int64)
        inside = (r >= 0) & (r < self.radius) & (z >= 0) & (z < self.length)
        ir = np.clip(ir, 0, self.cells_radial - 1)
        iz = np.clip(iz, 0, self.cells_axial - 1)
        return np.where(inside, iz * self.cells_radial + ir, -1)


@dataclass(frozen=True)
class PeriodicBoxMesh:
    """A periodic cube of ``cells``^3 equal cells; ``id = (iz * n + iy) * n + ix``."""

    length: float
    cells: int

    @property
    def n_cells(self) -> int:
        return self.cells**3

    @property
    def cell_size(self) -> float:
        return self.length / self.cells

    def ring_volumes(self) -> np.ndarray:
        """Cell volumes (named as on the axisymmetric mesh so kernels take either)."""
        return np.full(self.n_cells, self.cell_size**3)

    @cached_property
    def flight_grid(self) -> tuple[float, np.ndarray]:
        """(wrap_limit, faces) with which the box's free flight (``backends/numba/periodic.py``) wraps and locates
        without dividing: wrap_limit the least float x with fl(x/length) >= 1 (for 0 <= x < wrap_limit,
        floor(x/length) = 0); faces (cells + 1,) with faces[k] the least float x with fl(x/cell_size) >= k for
        k = 1 .. cells - 1, faces[0] = 0 and faces[cells] = inf."""
        faces = np.empty(self.cells + 1)
        faces[0], faces[self.cells] = 0.0, math.inf
        for k in range(1, self.cells):
            faces[k] = _least_reaching(float(k), self.cell_size, k * self.cell_size)
        return _least_reaching(1.0, self.length, self.length), faces
