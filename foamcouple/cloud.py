"""Parcel state as structure of arrays, kept sorted by cell.

Each parcel stands for ``weight`` real particles. Slots ``[0, n)`` are live; the arrays have spare
capacity so injection does not reallocate every step. A parcel marked with ``cell = -1`` (left the
domain) is dropped by the next :meth:`Cloud.sort`.

Two ways to group the parcels by cell (SPARTA sorts every step and reorders its particles in memory every
``reorder`` steps): :meth:`Cloud.sort` moves every array into cell order; :meth:`Cloud.index` only lists each
cell's slots (``members``), 8 bytes per parcel written instead of every array moved. After either, the parcels
of cell c are the slots ``members[cell_start[c] : cell_start[c + 1]]`` (after a sort, ``members`` is the identity).

State per parcel (bytes): position 24, velocity 24, angular velocity 24, weight 8, diameter 8,
density 8, cell 4, eddy velocity 24, eddy age 8, eddy lifetime 8 (the interaction time of the current
eddy: it expires when ``eddy_age >= eddy_lifetime``), id 8 — 148 bytes (``Cloud.BYTES_PER_PARCEL``).

A run that does not use an array (the eddy state without dispersion, in the box) builds its cloud with
``carried`` leaving it out: the sort then does not move it (its slots stop matching the parcels; nothing reads it).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from foamcouple.backends.numba import sort as _sort
from foamcouple.backends.numba import thread_count

VECTORS = ("position", "velocity", "omega", "eddy_velocity")
SCALARS = ("weight", "diameter", "density", "eddy_age", "eddy_lifetime")
INTEGERS = ("cell", "ident")
#: what the eddy or Langevin dispersion model alone reads and writes
DISPERSION_STATE = ("eddy_velocity", "eddy_age", "eddy_lifetime")
#: the arrays a cloud carries through its sort where no dispersion model runs (the box, dispersion off)
CARRIED_WITHOUT_DISPERSION = tuple(name for name in VECTORS + SCALARS if name not in DISPERSION_STATE)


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
    carried: tuple[str, ...] = VECTORS + SCALARS  # the float arrays the sort moves with their parcels

    BYTES_PER_PARCEL = 3 * 8 * len(VECTORS) + 8 * len(SCALARS) + 4 + 8

    def __post_init__(self) -> None:
        unknown = set(self.carried) - set(VECTORS + SCALARS)
        if unknown or not {"position", "velocity", "weight", "diameter", "density"} <= set(self.carried):
            raise ValueError(f"Cloud.carried: {sorted(self.carried)} must hold position, velocity, weight, diameter, "
                             f"density and only names of {VECTORS + SCALARS}")
        self._carried_vectors = tuple(name for name in VECTORS if name in self.carried)
        self._carried_scalars = tuple(name for name in SCALARS if name in self.carried)
        for name, array in _zeros(self.capacity).items():
            setattr(self, name, array)
        self.cell_start = _sort.empty_offsets(self.n_cells)
        self._sort_buffers(self.capacity)

    def _sort_buffers(self, capacity: int) -> None:
        """The members (the sort's order) and one spare per carried array (and ident): each gathered array is
        swapped with its spare."""
        self._order = np.zeros(capacity, dtype=np.int64)
        self._spare = {name: np.zeros((capacity, 3)) for name in self._carried_vectors}
        self._spare |= {name: np.zeros(capacity) for name in self._carried_scalars}
        self._spare["ident"] = np.zeros(capacity, dtype=np.int64)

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

    # --- group by cell -----------------------------------------------------------------------
    @property
    def members(self) -> np.ndarray:
        """The slots of the parcels by cell: cell c's are ``members[cell_start[c] : cell_start[c + 1]]`` (valid
        after :meth:`sort` or :meth:`index`, until parcels are added or moved)."""
        return self._order

    def index(self) -> int:
        """List each cell's slots in ``members`` (a counting sort of indices: no array moves, no slot is
        dropped; parcels with cell < 0 are left out); returns how many parcels are listed."""
        return int(_sort.counting_sort_order(self.cell, self.n, self.n_cells, self._order, self.cell_start,
                                             thread_count()))

    def sort(self) -> int:
        """Counting sort by cell, dropping parcels with cell < 0; returns how many were dropped.

        One parallel gather moves every carried array into its spare, which then takes its place (no copy
        back; the cells and the identity ``members`` are written from the offsets): hold no reference to a
        Cloud array across a sort."""
        order = self._order
        kept = _sort.counting_sort_order(self.cell, self.n, self.n_cells, order, self.cell_start, thread_count())
        names = (*self._carried_vectors, *self._carried_scalars, "ident")
        _sort.gather_parcels(tuple(getattr(self, name) for name in self._carried_vectors),
                             tuple(self._spare[name] for name in self._carried_vectors),
                             tuple(getattr(self, name) for name in self._carried_scalars),
                             tuple(self._spare[name] for name in self._carried_scalars),
                             self.ident, self._spare["ident"], order, kept)
        for name in names:
            self._spare[name], sorted_array = getattr(self, name), self._spare[name]
            setattr(self, name, sorted_array)
        _sort.fill_sorted(self.cell, order, self.cell_start, self.n_cells)
        dropped = self.n - int(kept)
        self.cell[kept : self.n] = -1
        self.n = int(kept)
        return dropped
