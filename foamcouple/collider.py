"""The DSMC collision stage of a particle step on the riser, as the tracker calls it: ``collider.collide(cloud, dt)``.

It holds what persists between steps — the scene's collision model, the ring volumes the number densities
refer to, the random stream (seed and step number), the counters and the real collisions per cell — and
calls :func:`collide` on the sorted cloud: the Python side of the kernels of
:mod:`foamcouple.backends.numba.collide` (the checks, g0 per cell, the scratch arrays :class:`CollideWorkspace`,
the :class:`CollisionCounters`, the errors naming scene keys). The box (``foamcouple/box.py``) and the riser's
tracker both collide through :class:`Collider`.

It also holds the model of the one-sided ``nanbu_babovsky`` bias and the warning built on it
(:func:`one_sided_rate_ratio`, :func:`one_sided_bias_warning`, :func:`ring_one_sided_bias_warning`), used by
the box and the riser alike.

**Why nanbu_babovsky undercounts in dense cells** (measured in ``tests/physics/test_dense_box.py``). A
one-sided update v_i' = v_i - a (g.k) k (a = (1 + e)/2) leaves the partner unchanged, so it moves the cell's
mean velocity by a (g.k) k / N and, on average, removes a^2 <(g.k)^2>/N = 4 a^2 T_w/N from the spread
sum(|v - <v>_cell|^2) = 3 (N - 1) T_w inside the cell (collision-weighted <(g.k)^2> = 4 T_w). With every parcel
updated at nu_w = nu sqrt(x), x = T_w/T, the spread inside a cell contracts while its parcels stay together:

    dx/dt = -(4/3) a^2 nu x^(3/2) / (N - 1) + m (1 - x)

and the energy goes into cell-to-cell differences of the mean velocity, which only parcels moving between
cells (rate m) turn back into spread inside a cell. In a closed cell x -> 0 (two parcels alone: |g| shrinks at
every update, by e^-1 in |g|^2 on average). The step and the sub-cycling enter only weakly (the model has no
dt; measured steady ratio 0.904 at nu dt = 0.15 and 0.923 at nu dt = 3, alpha = 0.3, 20 per cell: a flight of
3 collision lengths per step mixes a little more). The collision rate follows sqrt(x). Mixing rate, fitted
on the periodic box (alpha 0.1-0.55, 5-80 parcels per cell, cells of 6-580 collision lengths sqrt(T)/nu, a
uniform drift U up to 10 sqrt(T)): m = 16 sqrt(T)/h + 3 |U|/h for a cube of side h. The model's steady
ratio sqrt(x) matches the measured steady ratio with the deficit within x0.7-1.5 (21 runs; it overstates the
deficit at 5 parcels per cell, understates it by up to 30 % at alpha = 0.55). In the small-bias limit the
deficit is (2/3) a^2 nu / (m (N - 1)) = a^2 H / (24 (N - 1)), H = h nu/sqrt(T): it grows with the time parcels
stay in a cell (H/16 collisions), not with the step. Gas drag and walls, which also damp the cell-mean
differences, are not in the model, so on the riser it overstates the deficit.
"""

from __future__ import annotations

import math

import numpy as np

from dataclasses import dataclass, fields

from foamcouple.backends.numba.collide import BABOVSKY_PAIRS, COUNTERS, NANBU_BABOVSKY, collide_cells
from foamcouple.cloud import Cloud
from foamcouple.errors import FoamcoupleError
from foamcouple.physics.collision import COLLISION_SCHEMES
from foamcouple.physics.g0 import radial_distribution
from foamcouple.scene import MAX_SUB_CYCLES, Scene

#: predicted collision-rate deficit of nanbu_babovsky above which :func:`one_sided_bias_warning` warns
#: (the box tests resolve ~0.5 %; the model's deficit is within x0.7-1.5 of the measured one)
ONE_SIDED_TOLERANCE = 0.01
#: mixing rate of a cell's parcels with its neighbours', m = THERMAL_MIXING sqrt(T)/h + DRIFT_MIXING |U|/h
#: for a cube of side h and a mean drift U along one axis (fitted on the periodic box, module docstring)
THERMAL_MIXING = 16.0
DRIFT_MIXING = 3.0


def one_sided_rate_ratio(parcels_per_cell, cell_size, collision_frequency, temperature, flush_rate=0.0,
                         restitution=1.0):
    """Predicted steady Z_nanbu/Z of ``nanbu_babovsky`` per cell (broadcast arrays or scalars; 1 where a cell
    cannot collide: fewer than 2 parcels, nu = 0 or T = 0).

    ``parcels_per_cell`` N; ``cell_size`` h [m] with 3/h = sum over the directions parcels leave the cell by of
    1/h_a (a cube: its side; a ring cell of the riser: 3/(1/dr + 1/dz)); ``collision_frequency`` nu [1/s] per
    particle (n sigma <g> g0 at T, or the measured 2 Z/n); ``temperature`` T = <c^2>/3 [m^2/s^2] (the granular
    temperature); ``flush_rate`` [1/s] = sum_a |U_a|/h_a for a mean parcel velocity U through the cell
    (0 in the box). Mixing rate m = THERMAL_MIXING sqrt(T)/h + DRIFT_MIXING flush_rate; solves the module
    docstring's steady (4/3) a^2 x^(3/2)/(N - 1) = (1 - x) m/nu by bisection and returns sqrt(x)."""
    n = np.asarray(parcels_per_cell, dtype=float)
    h = np.asarray(cell_size, dtype=float)
    nu = np.asarray(collision_frequency, dtype=float)
    temp = np.asarray(temperature, dtype=float)
    flow = np.asarray(flush_rate, dtype=float)
    n, h, nu, temp, flow = np.broadcast_arrays(n, h, nu, temp, flow)
    a = 0.5 * (1.0 + float(restitution))
    active = (n >= 2.0) & (nu > 0.0) & (temp > 0.0) & (h > 0.0) & np.isfinite(nu) & np.isfinite(temp)
    with np.errstate(divide="ignore", invalid="ignore"):
        mixing = THERMAL_MIXING * np.sqrt(np.where(active, temp, 0.0)) / h + DRIFT_MIXING * np.abs(flow)
        r = np.where(active, mixing / np.where(active, nu, 1.0), 1.0)
        c = np.where(active, (4.0 / 3.0) * a * a / np.maximum(n - 1.0, 1.0), 1.0)
    lo, hi = np.zeros(n.shape), np.ones(n.shape)
    for _ in range(60):  # f(x) = c x^1.5 - (1 - x) r rises from -r to c: one root in [0, 1]
        x = 0.5 * (lo + hi)
        below = c * x**1.5 < (1.0 - x) * r
        lo, hi = np.where(below, x, lo), np.where(below, hi, x)
    ratio = np.where(active, np.sqrt(0.5 * (lo + hi)), 1.0)
    return float(ratio) if ratio.ndim == 0 else ratio


def one_sided_bias_warning(scheme: str, parcels_per_cell, cell_size, collision_frequency, temperature,
                           flush_rate=0.0, *, alpha=None, restitution: float = 1.0,
                           tolerance: float = ONE_SIDED_TOLERANCE) -> str | None:
    """The one-line warning (``foamcouple: warning: ...``) that ``nanbu_babovsky`` undercounts collisions here,
    or None: always None for another scheme; else None unless the predicted deficit 1 - Z_nanbu/Z
    (:func:`one_sided_rate_ratio`, same arguments, per cell) exceeds ``tolerance`` either in the
    collision-weighted mean over the cells (weights N nu) or in a cell with at least a tenth of the busiest
    cell's collisions (the worst such cell is quoted). ``alpha`` (per cell, optional) is only quoted in the text."""
    if scheme != "nanbu_babovsky":
        return None
    ratio = np.atleast_1d(one_sided_rate_ratio(parcels_per_cell, cell_size, collision_frequency, temperature,
                                               flush_rate, restitution))
    n, h, nu, temp = (np.broadcast_to(np.asarray(v, dtype=float), ratio.shape)
                      for v in (parcels_per_cell, cell_size, collision_frequency, temperature))
    with np.errstate(invalid="ignore", over="ignore"):
        weight = n * nu  # parcel collisions per unit time, up to the (equal) weight
    weight = np.where((ratio < 1.0) & np.isfinite(weight), weight, 0.0)
    if not weight.sum() > 0.0:
        return None
    deficit = 1.0 - ratio
    mean_deficit = float(weight @ deficit / weight.sum())
    worst = int(np.argmax(np.where(weight >= 0.1 * weight.max(), deficit, -1.0)))
    if max(mean_deficit, float(deficit[worst])) <= tolerance:
        return None
    size = h[worst] * nu[worst] / math.sqrt(temp[worst])
    where = f"{n[worst]:.3g} parcels per cell, " + (f"H = h nu/sqrt(T) = {size:.3g}" if math.isfinite(size)
                                                      else "a closed cell")
    if alpha is not None:
        where = f"alpha = {np.broadcast_to(np.asarray(alpha, dtype=float), ratio.shape)[worst]:.3g}, " + where
    if ratio.size > 1:
        where = f"where it is worst, {where}; collision-weighted mean {_percent(mean_deficit)}"
    default = " (the default)" if Scene().collisions.scheme == "babovsky_pairs" else ""
    return (f"foamcouple: warning: collisions.scheme = 'nanbu_babovsky' undercounts collisions by about "
            f"{_percent(deficit[worst])} ({where}): its one-sided update shrinks the velocity spread inside a "
            f"cell while parcels stay in it; use collisions.scheme=babovsky_pairs{default}")


def ring_one_sided_bias_warning(scheme: str, mesh, parcel_weight: float, number_density, collision_rate,
                                granular_temperature, velocity, *, alpha=None, restitution: float = 1.0,
                                tolerance: float = ONE_SIDED_TOLERANCE) -> str | None:
    """:func:`one_sided_bias_warning` for the riser's ring cells from an averaging window's per-cell fields:
    ``number_density`` n [1/m^3] (real particles), ``collision_rate`` Z [1/(m^3 s)], ``granular_temperature``
    [m^2/s^2], ``velocity`` (n_cells, 3) as (r, theta, z) [m/s], on ``mesh`` (AxisymmetricMesh) with
    ``parcel_weight`` W. Per cell: N = n V/W, nu = 2 Z/n, h = 3/(1/dr + 1/dz) (parcels leave a ring through
    its r and z faces), flush rate |u_r|/dr + |u_z|/dz."""
    ir, iz = mesh.ring_indices()
    dr, dz = np.diff(mesh.r_faces)[ir], np.diff(mesh.z_faces)[iz]
    n = np.asarray(number_density, dtype=float)
    parcels = n * mesh.ring_volumes() / float(parcel_weight)
    nu = np.divide(2.0 * np.asarray(collision_rate, dtype=float), n, out=np.zeros_like(n), where=n > 0.0)
    u = np.asarray(velocity, dtype=float)
    flush = np.abs(u[:, 0]) / dr + np.abs(u[:, 2]) / dz
    return one_sided_bias_warning(scheme, parcels, 3.0 / (1.0 / dr + 1.0 / dz), nu, granular_temperature, flush,
                                  alpha=alpha, restitution=restitution, tolerance=tolerance)


def _percent(fraction: float) -> str:
    value = 100.0 * float(fraction)
    return f"{value:.0f} %" if value >= 10.0 else f"{value:.2g} %"


# --- the Python side of the collision kernels (foamcouple/backends/numba/collide.py) -------------------
@dataclass
class CollisionCounters:
    """Counters of collision steps (sums, except the maxima)."""

    candidates: int = 0  # candidate tests (Nanbu: N per cell and sub-cycle; pairs: floor(N/2); ntc: pairs drawn)
    accepted: int = 0  # accepted tests (Nanbu: one-sided updates)
    collisions: float = 0.0  # binary collisions between parcels (a one-sided Nanbu update counts 1/2)
    real_collisions: float = 0.0  # real particle collisions (parcel weights applied)
    sub_cycles: int = 0  # sum over cells with >= 2 parcels of the sub-cycles used
    max_sub_cycles: int = 0  # largest sub-cycle count of one cell
    max_probability: float = 0.0  # largest acceptance probability met (Nanbu: N P_ik; pairs: p; ntc: ratio)
    probabilities_above_one: int = 0  # tests whose probability exceeded 1 (truncated: collisions lost)
    invalid_probabilities: int = 0  # negative or non-finite probabilities (bad input state)
    steps: int = 0

    def merge(self, other: "CollisionCounters") -> "CollisionCounters":
        """Accumulate ``other`` into self (sums and maxima); returns self."""
        for f in fields(self):
            a, b = getattr(self, f.name), getattr(other, f.name)
            setattr(self, f.name, max(a, b) if f.name.startswith("max_") else a + b)
        return self

    def as_dict(self) -> dict:
        return {f.name: getattr(self, f.name) for f in fields(self)}


class CollideWorkspace:
    """Scratch arrays of the collision step, grown when needed and reused between steps: allocating (and
    first touching) up to 48 bytes per parcel every step cost a third of the step at 1e7 parcels."""

    def __init__(self) -> None:
        self.perm = np.empty(1, dtype=np.int64)  # babovsky_pairs: the shuffled order of each cell
        self.old = np.empty((1, 6))  # nanbu_babovsky: start-of-sub-cycle v and omega
        self.per_cell = np.empty((0, len(COUNTERS)))

    def arrays(self, scheme: str, kept: int, slots: int, n_cells: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(perm, old, per_cell) for ``kept`` parcels grouped by cell in ``n_cells`` cells, within the first ``slots``
        slots (old is indexed by slot), per_cell zeroed."""
        code = COLLISION_SCHEMES.pick(scheme).code
        if code == BABOVSKY_PAIRS and len(self.perm) < kept:
            self.perm = np.empty(kept + kept // 4, dtype=np.int64)
        if code == NANBU_BABOVSKY and len(self.old) < slots:
            self.old = np.empty((slots + slots // 4, 6))
        if len(self.per_cell) != n_cells:
            self.per_cell = np.empty((n_cells, len(COUNTERS)))
        self.per_cell[:] = 0.0
        return self.perm, self.old, self.per_cell


def cell_volume_fraction(diameter, weight, cell_start, cell_volume, members: np.ndarray | None = None) -> np.ndarray:
    """Instantaneous alpha per cell, sum(W pi d^3/6)/V, from the parcels grouped by cell (cell c's are the slots
    ``members[cell_start[c]:cell_start[c + 1]]``; None: sorted, the slots themselves).

    In a cell of few parcels its fluctuations bias g0(alpha) upward (the correlation of N(N-1) with
    alpha is about 2 alpha g0'/(N g0)); pass a time- or ensemble-averaged alpha where one exists."""
    n_cells = cell_volume.shape[0]
    kept = int(cell_start[n_cells])
    slots = slice(0, kept) if members is None else members[:kept]
    solid = np.concatenate(([0.0], np.cumsum(weight[slots] * np.pi * diameter[slots] ** 3 / 6.0)))
    return (solid[cell_start[1:]] - solid[cell_start[:-1]]) / cell_volume


_CAND, _ACC, _COLL, _REAL, _SUB, _PMAX, _ABOVE, _INVALID, _NEEDED = (
    COUNTERS.index(name) for name in ("candidates", "accepted", "collisions", "real_collisions", "sub_cycles",
                                      "max_probability", "probabilities_above_one", "invalid_probabilities",
                                      "needed_sub_cycles"))



def collide(
    scheme: str,
    velocity: np.ndarray,
    omega: np.ndarray,
    diameter: np.ndarray,
    density: np.ndarray,
    weight: np.ndarray,
    cell_start: np.ndarray,
    cell_volume: np.ndarray,
    dt: float,
    *,
    restitution: float,
    friction: float,
    g0: str = "none",
    alpha_max: float = 0.6,
    max_probability: float = 0.5,
    seed: int = 0,
    step: int = 0,
    alpha: np.ndarray | None = None,
    max_sub_cycles: int = MAX_SUB_CYCLES,
    cell_collisions: np.ndarray | None = None,
    workspace: "CollideWorkspace | None" = None,
    members: np.ndarray | None = None,
) -> CollisionCounters:
    """One DSMC collision step over all cells; updates ``velocity`` and ``omega`` in place.

    Arrays are the Cloud's (any capacity), grouped by cell: cell c's parcels are the slots
    ``members[cell_start[c]:cell_start[c + 1]]`` (``Cloud.members`` after a sort or an index; None: the slots below
    ``cell_start[-1]`` sorted by cell).
    ``cell_volume`` (n_cells,) is the volume each cell's number density refers to (the ring volume on
    the riser). ``alpha`` (n_cells,) is the volume fraction for g0 (default: the instantaneous one of
    the parcels). ``cell_collisions`` (n_cells,), if given, accumulates real collisions per cell.
    ``workspace`` keeps the scratch arrays between steps (a fresh one is made when it is None).
    Raises FoamcoupleError for an unknown scheme or g0, or when a cell needs more than
    ``max_sub_cycles`` sub-cycles (that cell is then left uncollided)."""
    code = COLLISION_SCHEMES.pick(scheme).code
    if not 0.0 < max_probability <= 1.0:
        raise FoamcoupleError(f"collisions.max_probability = {max_probability} must lie in (0, 1]")
    n_cells = int(cell_volume.shape[0])
    if cell_start.shape[0] != n_cells + 1:
        raise FoamcoupleError(f"cell_start has {cell_start.shape[0]} offsets for {n_cells} cells")
    counters = CollisionCounters(steps=1)
    if code is None or n_cells == 0:  # "off": no kernel runs
        return counters
    if g0 == "none":
        g0_cell = np.ones(n_cells)
    else:
        if alpha is None:
            alpha = cell_volume_fraction(diameter, weight, cell_start, cell_volume, members)
        g0_cell = np.asarray(radial_distribution(g0, alpha, alpha_max), dtype=float) * np.ones(n_cells)
    kept = int(cell_start[n_cells])
    if members is None:
        members = np.arange(kept, dtype=np.int64)
    elif members.shape[0] < kept:
        raise FoamcoupleError(f"members lists {members.shape[0]} slots for {kept} parcels in cell_start")
    perm, old, per_cell = (workspace or CollideWorkspace()).arrays(scheme, kept, velocity.shape[0], n_cells)
    totals, maxima = collide_cells(
        code, velocity, omega, diameter, density, weight, cell_start.astype(np.int64, copy=False),
        members.astype(np.int64, copy=False),
        np.ascontiguousarray(cell_volume, dtype=float), g0_cell, float(dt), float(restitution), float(friction),
        float(max_probability), int(max_sub_cycles), int(seed), int(step), perm, old, per_cell,
    )  # fmt: skip
    counters.candidates = int(totals[_CAND])
    counters.accepted = int(totals[_ACC])
    counters.collisions = float(totals[_COLL])
    counters.real_collisions = float(totals[_REAL])
    counters.sub_cycles = int(totals[_SUB])
    counters.max_sub_cycles = int(maxima[_SUB])
    counters.max_probability = float(maxima[_PMAX])
    counters.probabilities_above_one = int(totals[_ABOVE])
    counters.invalid_probabilities = int(totals[_INVALID])
    if cell_collisions is not None:
        cell_collisions += per_cell[:, _REAL]
    if maxima[_NEEDED] > max_sub_cycles:
        too_many = int(np.count_nonzero(per_cell[:, _NEEDED] > max_sub_cycles))
        raise FoamcoupleError(
            f"collision step: {too_many} cell(s) need up to {maxima[_NEEDED]:.3g} sub-cycles "
            f"(limit {max_sub_cycles}) to keep the acceptance probability below {max_probability}: "
            "lower particles.dt or raise collisions.max_probability"
        )
    return counters


class Collider:
    """The collision stage of a scene: ``collide(cloud, dt)`` once per step on the cloud sorted or indexed by cell.

    ``cell_volumes`` are the volumes the cells' number densities refer to; ``step`` is the stream's step
    number of the first call (each call takes the next); ``alpha`` (per cell) the volume fraction for g0
    (None: the instantaneous one of the parcels)."""

    def __init__(self, scene: Scene, cell_volumes: np.ndarray, *, step: int = 0,
                 alpha: np.ndarray | None = None) -> None:
        self.model = scene.collisions
        COLLISION_SCHEMES.pick(self.model.scheme)
        self.cell_volumes = np.ascontiguousarray(cell_volumes, dtype=float)
        self.seed = scene.run.seed
        self.step = int(step)
        self.alpha: np.ndarray | None = alpha  # time-averaged alpha for g0 (None: the instantaneous one)
        self.workspace = CollideWorkspace()
        self.reset_counters()

    def reseed(self, seed: int) -> None:
        self.seed, self.step = int(seed), 0

    def reset_counters(self) -> None:
        self.totals = CollisionCounters()
        self.collisions_per_cell = np.zeros(len(self.cell_volumes))

    def collide(self, cloud: Cloud, dt: float) -> CollisionCounters:
        m = self.model
        counters = collide(
            m.scheme, cloud.velocity, cloud.omega, cloud.diameter, cloud.density, cloud.weight, cloud.cell_start,
            self.cell_volumes, dt, restitution=m.restitution, friction=m.friction, g0=m.g0, alpha_max=m.alpha_max,
            max_probability=m.max_probability, seed=self.seed, step=self.step, alpha=self.alpha,
            cell_collisions=self.collisions_per_cell, workspace=self.workspace, members=cloud.members,
        )
        self.step += 1
        self.totals.merge(counters)
        return counters

    def counters(self) -> dict[str, float]:
        return self.totals.as_dict()
