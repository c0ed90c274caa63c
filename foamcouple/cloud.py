"""Parcel state as structure of arrays, kept sorted by cell.

Each parcel stands for ``weight`` real particles. Slots ``[0, n)`` are live; the arrays have spare
capacity so injection does not reallocate every step. A parcel marked with ``cell = -1`` (left the
domain) is dropped by the next :meth:`Cloud.sort`.

State per parcel (bytes): position 24, velocity 24, angular velocity 24, weight 8, diameter 8,
density 8, cell 4, eddy velocity 24, eddy age 8, eddy lifetime 8 (the interaction time of the current
eddy: it expires when ``eddy_age >= eddy_lifetime``), id 8 — 148 bytes (``Cloud.BYTES_PER_PARCEL``).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from foamcouple.backends.numba import sort as _sort

VECTORS = ("position", "velocity", "omega", "eddy_velocity")
SCALARS = ("weight", "diameter", "density", "eddy_age", "eddy_lifetime")
INTEGERS = ("cell", "ident")


def _zeros(capacity: int) -> dict[str, np.ndarray]:
    arrays = {name: np.zeros((capacity, 3)) for name in VECTORS}
    arrays |= {name: np.zeros(capacity) for name in SCALARS}
    arrays["cell"] = np.full(capacity, -1, dtype=np.int32)
    arrays["ident"] = np.zeros(capacity, dtype=np.int64)
    return arrays


@dataclass
class Cloud:
    """Structure-of-arrays parcel state; ``n`` live parcels in slots ``[0, n)``."""

    n_cells: int
    capacity: int = 1024
    n: int = 0
    next_ident: int = 0
    cell_start: np.ndarray = field(init=False)
    position: np.ndarray = field(init=False)
    velocity: np.ndarray = field(init=False)
    omega: np.ndarray = field(init=False)
    eddy_velocity: np.ndarray = field(init=False)
    weight: np.ndarray = field(init=False)
    diameter: np.ndarray = field(init=False)
    density: np.ndarray = field(init=False)
    eddy_age: np.ndarray = field(init=False)
    eddy_lifetime: np.ndarray = field(init=False)
    cell: np.ndarray = field(init=False)
    ident: np.ndarray = field(init=False)

    BYTES_PER_PARCEL = 3 * 8 * len(VECTORS) + 8 * len(SCALARS) + 4 + 8

    def __post_init__(self) -> None:
        for name, array in _zeros(self.capacity).items():
            setattr(self, name, array)
        self.cell_start = _sort.empty_offsets(self.n_cells)
        self._sort_buffers(self.capacity)

    def _sort_buffers(self, capacity: int) -> None:
        """The sort's order and one spare array per kind: each gathered array is swapped with its spare."""
        self._order = np.zeros(capacity, dtype=np.int64)
        self._spare = {"vector": np.zeros((capacity, 3)), "scalar": np.zeros(capacity),
                       "cell": np.full(capacity, -1, dtype=np.int32), "ident": np.zeros(capacity, dtype=np.int64)}

    # --- capacity ----------------------------------------------------------------------------
    def reserve(self, capacity: int) -> None:
        """Grow the arrays to hold at least ``capacity`` parcels (amortised doubling)."""
        if capacity <= self.capacity:
            return
        new_capacity = max(capacity, 2 * self.capacity)
        for name, array in _zeros(new_capacity).items():
            array[: self.n] = getattr(self, name)[: self.n]
            setattr(self, name, array)
        self.capacity = new_capacity
        self._sort_buffers(new_capacity)

    def add(self, count: int) -> slice:
        """Append ``count`` parcels with fresh ids; returns their slots for the caller to fill."""
        self.reserve(self.n + count)
        slots = slice(self.n, self.n + count)
        self.ident[slots] = np.arange(self.next_ident, self.next_ident + count)
        self.eddy_age[slots] = 0.0
        self.eddy_lifetime[slots] = 0.0  # expired: the first sub-step draws an eddy
        self.eddy_velocity[slots] = 0.0
        self.omega[slots] = 0.0
        self.next_ident += count
        self.n += count
        return slots

    # --- views -------------------------------------------------------------------------------
    def live(self, name: str) -> np.ndarray:
        return getattr(self, name)[: self.n]

    @property
    def mass(self) -> np.ndarray:
        """Mass of one real particle of each live parcel [kg]."""
        d = self.live("diameter")
        return self.live("density") * np.pi * d**3 / 6.0

    @property
    def real_mass(self) -> float:
        """Mass of all real particles the live parcels stand for [kg]."""
        return float(np.sum(self.live("weight") * self.mass))

    @property
    def resident(self) -> np.ndarray:
        """Mask of the live slots still in the domain (``cell >= 0``; the others await the next sort)."""
        return self.live("cell") >= 0

    @property
    def resident_count(self) -> int:
        return int(np.count_nonzero(self.resident))

    @property
    def resident_mass(self) -> float:
        """Real mass of the parcels in the domain [kg] (excludes slots marked ``cell < 0``)."""
        return float(np.sum((self.live("weight") * self.mass)[self.resident]))

    # --- sort by cell ------------------------------------------------------------------------
    def sort(self) -> int:
        """Counting sort by cell, dropping parcels with cell < 0; returns how many were dropped.

        Each array is gathered into a spare of its kind that then takes its place (one pass per array,
        no copy back): hold no reference to a Cloud array across a sort."""
        kept = _sort.counting_sort_order(self.cell, self.n, self.n_cells, self._order, self.cell_start)
        order = self._order
        for names, kind, gather in ((VECTORS, "vector", _sort.gather_rows), (SCALARS, "scalar", _sort.gather),
                                    (("cell",), "cell", _sort.gather), (("ident",), "ident", _sort.gather)):
            for name in names:
                spare = self._spare[kind]
                gather(getattr(self, name), order, kept, spare)
                self._spare[kind] = getattr(self, name)
                setattr(self, name, spare)
        dropped = self.n - int(kept)
        self.cell[kept : self.n] = -1
        self.n = int(kept)
        return dropped

