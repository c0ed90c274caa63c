"""The particle tracker: inject at the inlet, move (drag, gravity, eddy dispersion, walls), remove at the
outlet, sort by cell, and keep the mass balance — orchestration only; the kernels are in
:mod:`foamcouple.backends.numba.move` and :mod:`foamcouple.backends.numba.stats`.

Injection (DESIGN §3): the inlet z = 0 takes a solids mass flux G_s [kg/m^2 s] over the whole pipe
area pi R^2 at the inlet particle velocity v_in along z. Each step brings in ``G_s pi R^2 dt`` of real
mass as whole parcels (the fraction of a parcel left over is carried to the next step, so the injected
mass is exact on average and counted exactly as injected). Parcel centres are uniform over the disc
r <= R - d/2 (uniform in r^2, not in r) and, as if they had entered at a uniform random moment of the
step, at z = v_in dt U, U ~ U(0, 1).

Parcel weight: unless the caller passes ``parcel_weight``, it is set so that ``particles.parcels``
parcels would be resident if parcels crossed the riser at v_res = max(v_in, U_g - v_t): residence time
L / v_res, resident mass ``G_s pi R^2 L / v_res``, ``W = resident mass / (parcels m_p)``. Slip and
clustering make the real residence differ; pass the weight when that matters.

Mass balance: ``injected == left (outlet + inlet) + resident`` to round-off; parcels that would have
ended a step outside the domain are counted (``wall_hits`` bounce back, ``rescued`` are brought back
inside after round-off or too many bounces), never deleted.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from foamcouple.backends.numba import move as _move
from foamcouple.backends.numba import set_threads
from foamcouple.backends.numba import stats as _stats
from foamcouple.cloud import INTEGERS, SCALARS, VECTORS, Cloud
from foamcouple.errors import FoamcoupleError
from foamcouple.gas_field import GasField
from foamcouple.mesh import AxisymmetricMesh
from foamcouple.physics.dispersion import dispersion_code
from foamcouple.physics.drag import STANDARD_GRAVITY, drag_model, terminal_velocity
from foamcouple.timers import PhaseTimers

GRAVITY = (0.0, 0.0, -STANDARD_GRAVITY)  # z is the riser axis, up


def mesh_arguments(mesh: AxisymmetricMesh) -> tuple:
    """(radius, length, nr, nz, dr0, growth, log_growth, dz, r_faces): the mesh as the kernels take it."""
    growth = mesh.growth
    return (float(mesh.radius), float(mesh.length), int(mesh.cells_radial), int(mesh.cells_axial),
            float(mesh.first_radial_size), float(growth), float(math.log(growth)) if growth != 1.0 else 0.0,
            float(mesh.length / mesh.cells_axial), np.ascontiguousarray(mesh.r_faces, dtype=np.float64))


def residence_velocity(scene) -> float:
    """Mean rise speed a parcel is expected to have: the inlet speed, or, where the gas carries the
    particles, the fully accelerated U_g - v_t if that is faster (Schiller–Naumann terminal velocity)."""
    p, g = scene.particles, scene.gas
    if not scene.has_gas:
        return p.velocity
    v_t = terminal_velocity(drag_model(p.drag), p.diameter, p.density, g.density, g.viscosity)
    return max(p.velocity, g.velocity - v_t)


def default_parcel_weight(scene, mesh: AxisymmetricMesh) -> float:
    """W such that ``particles.parcels`` parcels are resident for a residence time L / v_res
    (:func:`residence_velocity`); slip, clusters and a dense bottom zone make the real count differ."""
    particles = scene.particles
    if particles.velocity <= 0.0 or particles.mass_flux <= 0.0:
        raise FoamcoupleError("particles.velocity and particles.mass_flux must be > 0 to set the parcel weight: "
                              "pass parcel_weight instead")
    resident_mass = particles.mass_flux * math.pi * mesh.radius**2 * mesh.length / residence_velocity(scene)
    particle_mass = particles.density * math.pi * particles.diameter**3 / 6.0
    return resident_mass / (particles.parcels * particle_mass)


@dataclass
class PsicAccumulator:
    """Per-cell drag sums for the PSIC two-way coupling (DESIGN §6), filled by :meth:`Tracker.step`.

    ``beta_time[c] = sum W m_p/tau_p h`` [kg] and ``beta_displacement[c] = sum W m_p/tau_p (dx_r, dx_z)``
    [kg m] over the parcels' (sub-)steps in cell c, and ``elapsed`` the time summed [s]. Then
    ``beta = beta_time / (T V_ring)`` [kg/m^3 s] and ``beta v_p = beta_displacement / (T V_ring)``.
    """

    n_cells: int
    chunks: int = 1
    beta_time: np.ndarray = field(init=False)
    beta_displacement: np.ndarray = field(init=False)
    elapsed: float = 0.0

    def __post_init__(self) -> None:
        self.beta_time = np.zeros((self.chunks, self.n_cells))
        self.beta_displacement = np.zeros((self.chunks, self.n_cells, 2))

    def reset(self) -> None:
        self.beta_time[:] = 0.0
        self.beta_displacement[:] = 0.0
        self.elapsed = 0.0

    def merge(self, other: "PsicAccumulator") -> None:
        """Add another window's sums (e.g. a batch of the averaging window) to these."""
        self.beta_time += other.beta_time
        self.beta_displacement += other.beta_displacement
        self.elapsed += other.elapsed

    def beta(self, ring_volumes: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(beta [kg/m^3 s], beta v_p (n_cells, 2) radial/axial [kg/m^2 s^2]) averaged over ``elapsed``."""
        if self.elapsed <= 0.0:
            raise FoamcoupleError("PSIC accumulator holds no time yet")
        scale = 1.0 / (self.elapsed * ring_volumes)
        return self.beta_time.sum(axis=0) * scale, self.beta_displacement.sum(axis=0) * scale[:, None]


@dataclass
class CellStatistics:
    """Time averages per cell over a window of samples (number density, volume fraction, mean velocity,
    granular temperature, solids mass flux); :meth:`Tracker.step` samples it after each move."""

    ring_volumes: np.ndarray
    sums: np.ndarray = field(init=False)
    elapsed: float = 0.0

    def __post_init__(self) -> None:
        self.sums = np.zeros((len(self.ring_volumes), _stats.N_COLUMNS))

    def reset(self) -> None:
        self.sums[:] = 0.0
        self.elapsed = 0.0

    def merge(self, other: "CellStatistics") -> None:
        """Add another window's sums (e.g. a batch of the averaging window) to these."""
        self.sums += other.sums
        self.elapsed += other.elapsed

    def sample(self, cloud: Cloud, dt: float) -> None:
        _stats.accumulate(cloud.n, cloud.position, cloud.velocity, cloud.weight, cloud.diameter, cloud.density,
                          cloud.cell, dt, self.sums)
        self.elapsed += dt

    def result(self) -> dict[str, np.ndarray]:
        """Per cell: ``number_density`` [1/m^3], ``volume_fraction`` [-], ``velocity`` (n_cells, 3) mass-weighted
        (r, theta, z) [m/s], ``granular_temperature`` <|v - v_mean|^2>/3 mass-weighted [m^2/s^2], ``mass_flux``
        axial solids mass flux [kg/m^2 s]. Cells never visited have zero density, velocity and temperature."""
        if self.elapsed <= 0.0:
            raise FoamcoupleError("cell statistics hold no samples yet")
        s, scale = self.sums, 1.0 / (self.elapsed * self.ring_volumes)
        mass = s[:, _stats.MASS]
        safe = np.where(mass > 0.0, mass, 1.0)
        velocity = s[:, _stats.MOMENTUM_R:_stats.MOMENTUM_Z + 1] / safe[:, None]
        temperature = np.maximum(s[:, _stats.ENERGY] / safe - np.sum(velocity**2, axis=1), 0.0) / 3.0
        return {
            "number_density": s[:, _stats.NUMBER] * scale,
            "volume_fraction": s[:, _stats.VOLUME] * scale,
            "velocity": np.where(mass[:, None] > 0.0, velocity, 0.0),
            "granular_temperature": np.where(mass > 0.0, temperature, 0.0),
            "mass_flux": s[:, _stats.MOMENTUM_Z] * scale,
        }


@dataclass
class MassBalance:
    """Cumulative real masses [kg] and parcel counts; ``injected - left - resident`` is round-off."""

    injected_mass: float = 0.0
    injected_parcels: int = 0
    counters: np.ndarray = field(default_factory=lambda: np.zeros(_move.N_COUNTERS))

    @property
    def outlet_mass(self) -> float:
        return float(self.counters[_move.OUTLET_MASS])

    @property
    def inlet_mass(self) -> float:
        return float(self.counters[_move.INLET_MASS])

    @property
    def left_mass(self) -> float:
        return self.outlet_mass + self.inlet_mass

    def as_dict(self) -> dict[str, float]:
        out = {"injected_mass": self.injected_mass, "injected_parcels": float(self.injected_parcels)}
        out |= {name: float(v) for name, v in zip(_move.COUNTER_NAMES, self.counters)}
        return out


class Tracker:
    """Parcels in a gas field on the axisymmetric mesh; :meth:`step` is one particle time step.

    ``threads``: Numba threads for the kernels (``None``: the scene's ``run.threads``); with 1 the serial move
    kernel runs, with more the threaded one, which gives the same parcel states (random streams keyed by
    parcel id). ``gravity``: Cartesian vector [m/s^2], z up the axis.
    """

    def __init__(self, scene, gas: GasField, *, parcel_weight: float | None = None, threads: int | None = None,
                 gravity: tuple[float, float, float] = GRAVITY, inject: bool = True) -> None:
        self.scene = scene
        self.particles = scene.particles
        self.mesh = gas.mesh
        self.gas = gas
        self.drag = drag_model(self.particles.drag)
        self.dispersion = dispersion_code(scene.dispersion.model, scene.dispersion.lifetime)
        self.c_mu = scene.dispersion.C_mu
        self.gravity = tuple(float(g) for g in gravity)
        self.inject_enabled = inject
        self.parcel_weight = (parcel_weight if parcel_weight is not None
                              else default_parcel_weight(scene, self.mesh))
        self.cloud = Cloud(self.mesh.n_cells, capacity=max(1024, int(1.2 * self.particles.parcels)))
        self.balance = MassBalance()
        self.threads = set_threads(threads if threads is not None else scene.run.threads)
        self.steps = 0
        self.time = 0.0
        self._mesh_args = mesh_arguments(self.mesh)
        self._timers = PhaseTimers()
        self._carry = 0.0
        self._counters = np.zeros((self.threads, _move.N_COUNTERS))
        self._dummy = _move.dummy_accumulators(self.threads if self.threads > 1 else 0)
        self._eddy_scales = self._cell_eddy_scales(gas)
        self.reseed(scene.run.seed)

    def reseed(self, seed: int) -> None:
        """Restart the kernel and injection random streams (each outer iteration, so a resume repeats it).
        The move kernel's streams are keyed by (seed, moves since the reseed, parcel id)."""
        self._rng = np.random.default_rng(seed)
        self._seed = int(seed)
        self._moves = 0

    # --- the gas -------------------------------------------------------------------------------
    def set_gas(self, gas: GasField) -> None:
        """Track in a new gas field on the same mesh (after an outer iteration)."""
        if gas.mesh != self.mesh:
            raise FoamcoupleError("Tracker.set_gas: the new gas field is on another mesh")
        self.gas = gas
        self._eddy_scales = self._cell_eddy_scales(gas)

    def _cell_eddy_scales(self, gas: GasField) -> np.ndarray:
        """(sigma, l_e, t_e) per cell for the move kernel (:func:`move.eddy_scales`)."""
        scales = np.empty((self.mesh.n_cells, 3))
        _move.eddy_scales(np.ascontiguousarray(gas.k, dtype=float), np.ascontiguousarray(gas.epsilon, dtype=float),
                          float(self.c_mu), scales)
        return scales

    # --- injection -----------------------------------------------------------------------------
    def add_parcels(self, position: np.ndarray, velocity: np.ndarray, *, weight: float | None = None,
                    diameter: float | None = None, density: float | None = None) -> slice:
        """Add parcels at given positions and velocities (counted as injected); returns their slots."""
        position = np.atleast_2d(np.asarray(position, dtype=float))
        count = len(position)
        slots = self.cloud.add(count)
        c = self.cloud
        c.position[slots] = position
        c.velocity[slots] = velocity
        c.weight[slots] = self.parcel_weight if weight is None else weight
        c.diameter[slots] = self.particles.diameter if diameter is None else diameter
        c.density[slots] = self.particles.density if density is None else density
        r = np.sqrt(position[:, 0] ** 2 + position[:, 1] ** 2)
        c.cell[slots] = self.mesh.locate(r, position[:, 2])
        if np.any(c.cell[slots] < 0):
            c.n -= count
            raise FoamcoupleError("Tracker.add_parcels: a parcel lies outside the domain")
        self.balance.injected_mass += float(np.sum(c.weight[slots] * c.density[slots] * np.pi
                                                   * c.diameter[slots] ** 3 / 6.0))
        self.balance.injected_parcels += count
        return slots

    def inject(self, dt: float) -> int:
        """Bring in one step's inlet mass ``G_s pi R^2 dt`` as parcels; returns how many."""
        p = self.particles
        particle_mass = p.density * math.pi * p.diameter**3 / 6.0
        self._carry += p.mass_flux * math.pi * self.mesh.radius**2 * dt / (self.parcel_weight * particle_mass)
        count = int(self._carry)
        self._carry -= count
        if count == 0:
            return 0
        rng = self._rng
        r = (self.mesh.radius - 0.5 * p.diameter) * np.sqrt(rng.random(count))
        phi = 2.0 * np.pi * rng.random(count)
        z = np.minimum(p.velocity * dt * rng.random(count), np.nextafter(self.mesh.length, 0.0))
        position = np.column_stack((r * np.cos(phi), r * np.sin(phi), z))
        velocity = np.zeros((count, 3))
        velocity[:, 2] = p.velocity
        self.add_parcels(position, velocity)
        return count

    # --- one step ------------------------------------------------------------------------------
    def move(self, dt: float, psic: PsicAccumulator | None = None) -> np.ndarray:
        """Advance every resident parcel by dt; returns this move's counters (``move.COUNTER_NAMES``)."""
        c, g, p = self.cloud, self.gas, self.particles
        counters = self._counters
        counters[:] = 0.0
        if psic is not None:
            if psic.chunks != (self.threads if self.threads > 1 else 1) or psic.n_cells != self.mesh.n_cells:
                raise FoamcoupleError("PsicAccumulator: build it with Tracker.psic_accumulator()")
            beta_time, beta_displacement = ((psic.beta_time, psic.beta_displacement) if self.threads > 1
                                            else (psic.beta_time[0], psic.beta_displacement[0]))
        else:
            beta_time, beta_displacement = self._dummy
        args = (c.n, c.position, c.velocity, c.omega, c.eddy_velocity, c.eddy_age, c.eddy_lifetime, c.weight,
                c.diameter, c.density, c.cell, c.ident, g.u_r, g.u_z, self._eddy_scales, *self._mesh_args,
                float(dt), *self.gravity, float(g.density), float(g.viscosity), self.drag.code, self.dispersion,
                self._seed, self._moves, float(p.wall_restitution), float(p.wall_friction))
        if self.threads > 1:
            _move.move_threaded(*args, counters, psic is not None, beta_time, beta_displacement)
        else:
            _move.move(*args, counters[0], psic is not None, beta_time, beta_displacement)
        self._moves += 1
        if psic is not None:
            psic.elapsed += dt
        step_counters = counters.sum(axis=0)
        self.balance.counters += step_counters
        return step_counters

    def psic_accumulator(self) -> PsicAccumulator:
        """An accumulator shaped for this tracker's kernel (one row per thread)."""
        return PsicAccumulator(self.mesh.n_cells, chunks=self.threads if self.threads > 1 else 1)

    def cell_statistics(self) -> CellStatistics:
        return CellStatistics(self.mesh.ring_volumes())

    def step(self, dt: float | None = None, *, psic: PsicAccumulator | None = None,
             statistics: CellStatistics | None = None, collide=None,
             timers: PhaseTimers | None = None) -> np.ndarray:
        """move → sort (every ``particles.sort_interval`` steps; every step when there is a ``collide``) →
        ``collide(cloud, dt)`` → inject → sample statistics. ``timers`` collects wall time per phase."""
        timers = timers if timers is not None else self._timers
        dt = self.particles.dt if dt is None else float(dt)
        with timers("move"):
            counters = self.move(dt, psic)
        self.steps += 1
        self.time += dt
        if collide is not None or self.steps % self.particles.sort_interval == 0:
            with timers("sort"):
                self.cloud.sort()
        if collide is not None:
            with timers("collide"):
                collide(self.cloud, dt)
        with timers("inject"):
            if self.inject_enabled:
                self.inject(dt)
        if statistics is not None:
            with timers("statistics"):
                statistics.sample(self.cloud, dt)
        return counters

    def run(self, steps: int, dt: float | None = None, **kwargs) -> None:
        for _ in range(steps):
            self.step(dt, **kwargs)

    # --- checkpoint --------------------------------------------------------------------------
    def state(self) -> dict[str, np.ndarray]:
        """Everything needed to continue tracking, as arrays (for ``np.savez``)."""
        c = self.cloud
        arrays = {f"cloud_{name}": c.live(name).copy() for name in (*VECTORS, *SCALARS, *INTEGERS)}
        return arrays | {
            "counters": self.balance.counters.copy(),
            "scalars": np.array([self.balance.injected_mass, self.balance.injected_parcels, self.steps, self.time,
                                 self._carry, c.next_ident], dtype=float),
        }

    def restore(self, state) -> None:
        """Continue from :meth:`state` (same scene and mesh)."""
        c = self.cloud
        count = len(state["cloud_cell"])
        c.n = 0
        c.reserve(count)
        for name in (*VECTORS, *SCALARS, *INTEGERS):
            getattr(c, name)[:count] = state[f"cloud_{name}"]
        c.n = count  # in the saved order (not re-sorted): the random streams then repeat exactly
        self.balance.counters[:] = state["counters"]
        injected_mass, injected_parcels, steps, time_, carry, next_ident = state["scalars"]
        self.balance.injected_mass, self.balance.injected_parcels = float(injected_mass), int(injected_parcels)
        self.steps, self.time, self._carry, c.next_ident = int(steps), float(time_), float(carry), int(next_ident)

    # --- checks --------------------------------------------------------------------------------
    @property
    def resident_mass(self) -> float:
        return self.cloud.resident_mass

    @property
    def mass_defect(self) -> float:
        """injected - left - resident [kg]: round-off only."""
        return self.balance.injected_mass - self.balance.left_mass - self.resident_mass

    def outside_count(self) -> int:
        """Resident parcels whose position is outside the domain or disagrees with their cell (should be 0)."""
        c = self.cloud
        mask = c.resident
        pos = c.live("position")[mask]
        r = np.sqrt(pos[:, 0] ** 2 + pos[:, 1] ** 2)  # as the kernel computes it, to the last bit
        cells = self.mesh.locate(r, pos[:, 2])
        return int(np.count_nonzero((cells < 0) | (cells != c.live("cell")[mask])))
