"""The coupled momentum box: uniform gas and particles with an initial slip, two-way coupled (DESIGN §8).

It exercises the riser's own coupling path — the tracker's move kernel with its PSIC accumulation, the
semi-implicit sources of :mod:`foamcouple.psic` and an implicit gas update — on a problem with an exact
answer. For Stokes drag the slip s = v − u obeys ds/dt = −(1 + Φ) s / τ_p (Φ the particle-to-gas mass
ratio), and the total momentum ρ_g u + Φ ρ_g v̄ is constant.

One step is an inner (outer-loop-like) iteration on the gas velocity u′ at the end of the step: move the
parcels for Δt in gas u′, accumulate β and the momentum the gas gave them, solve the gas cell with the semi-implicit source (the exact momentum the parcels took, split about u′),
``u′ ← (u + Δt particleForce) / (1 + Δt particleSp)``, repeat until u′ is fixed. The gas cell is the coupled
loop's analytic gas step (:class:`foamcouple.uniform_gas.UniformGas` with response time Δt, fed through the
seam :class:`foamcouple.gas_step.GasStep`), the sources :mod:`foamcouple.psic`'s. It does not run
:class:`foamcouple.coupling.CoupledRun` itself: that loop answers a steady state (a warm-up and an averaging
window per outer iteration, injection, the residence-limited coefficient, under-relaxation, noise-based
convergence), this box a transient, every step iterated to its fixed point from the same parcel state with
the raw β and no relaxation, on which the exact ratio r below rests. At the fixed point the gas
gains exactly the momentum the parcels lost (to round-off), and the slip decays per step by

    r = e^{−x} / (1 + Φ (1 − e^{−x})),   x = Δt/τ_p,

monotone for every Δt (no oscillation), r → e^{−(1+Φ)x} as x → 0. The iteration contracts by
Δt·Sp (1 − c)/(1 + Δt·Sp) < 1 with c = (1 − e^{−x})/x, so it converges for every Φ.

The box is homogeneous, so positions do not matter: it is one cell far larger than the distance a parcel
travels (checked: no parcel reaches a wall or the outlet).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from foamcouple.errors import FoamcoupleError
from foamcouple.gas_field import GasField
from foamcouple.gas_step import Sources
from foamcouple.mesh import AxisymmetricMesh
from foamcouple.psic import semi_implicit_sources
from foamcouple.scene import Scene, scene_from_dict
from foamcouple.tracker import Tracker
from foamcouple.uniform_gas import UniformGas

BOX_SIZE = 1.0  # [m]: one cell, larger than a parcel's path (small coordinates keep displacements exact)
INNER_TOLERANCE = 1e-13  # on |Δu′| relative to the initial slip (the kernel's round-off floor is ~1e-14)
MAX_INNER = 200


@dataclass
class MomentumBoxResult:
    time: np.ndarray
    gas_velocity: np.ndarray
    particle_velocity: np.ndarray  # mass-weighted mean
    total_momentum: np.ndarray  # per unit box volume [kg/m² s]
    inner_iterations: np.ndarray
    phi: float
    tau: float
    wall_hits: float

    @property
    def slip(self) -> np.ndarray:
        return self.particle_velocity - self.gas_velocity

    def discrete_ratio(self, dt: float) -> float:
        """Slip decay per step the scheme should give exactly."""
        x = dt / self.tau
        return math.exp(-x) / (1.0 + self.phi * (1.0 - math.exp(-x)))


def _scene(parcels: int, dt: float) -> Scene:
    return scene_from_dict({
        "scene": {"kind": "riser", "name": "momentum-box"},
        "particles": {"drag": "Stokes", "dt": dt, "parcels": parcels, "wall_restitution": 1.0, "wall_friction": 0.0},
        "dispersion": {"model": "off"},
        "collisions": {"scheme": "off"},
    })


def run_momentum_box(phi: float, *, parcels: int = 64, slip: float = 1.0, tau_steps: float = 100.0,
                     decay_times: float = 5.0, diameter: float = 1e-4, density: float = 1000.0,
                     gas_density: float = 1.2, viscosity: float = 1.8e-5, seed: int = 1) -> MomentumBoxResult:
    """Run until the slip has decayed by ``decay_times`` e-folds, with Δt = τ_p / ((1 + Φ) tau_steps)."""
    if phi <= 0:
        raise FoamcoupleError(f"momentum box: Φ = {phi} must be > 0")
    tau = density * diameter**2 / (18.0 * viscosity)
    dt = tau / ((1.0 + phi) * tau_steps)
    steps = int(math.ceil(decay_times * tau_steps))
    mesh = AxisymmetricMesh(BOX_SIZE, BOX_SIZE, 1, 1, 1.0, 5.0)
    volume = float(mesh.ring_volumes()[0])
    particle_mass = density * math.pi * diameter**3 / 6.0
    weight = phi * gas_density * volume / (parcels * particle_mass)
    scene = _scene(parcels, dt)
    gas_u = 0.0
    tracker = Tracker(scene, GasField.uniform(mesh, u_z=gas_u, density=gas_density, viscosity=viscosity),
                      parcel_weight=weight, threads=1, gravity=(0.0, 0.0, 0.0), inject=False)
    rng = np.random.default_rng(seed)
    position = 0.01 * BOX_SIZE * rng.uniform(-1, 1, (parcels, 3))
    position[:, 2] += 0.25 * BOX_SIZE
    velocity = np.zeros((parcels, 3))
    velocity[:, 2] = gas_u + slip
    tracker.add_parcels(position, velocity, diameter=diameter, density=density)
    cloud = tracker.cloud
    masses = weight * particle_mass

    def momentum() -> tuple[float, float]:
        v = float(np.mean(cloud.live("velocity")[:, 2]))
        return v, (gas_density * gas_u * volume + masses * parcels * v) / volume

    times, gas, particles, total, inner = [0.0], [gas_u], [], [], []
    v, p = momentum()
    particles.append(v)
    total.append(p)
    for step in range(steps):
        saved = {name: cloud.live(name).copy() for name in ("position", "velocity", "cell")}
        guess, change = gas_u, math.inf
        cell = UniformGas(mesh, u_z=gas_u, response_time=dt, density=gas_density, viscosity=viscosity)
        for iteration in range(1, MAX_INNER + 1):
            for name, values in saved.items():
                cloud.live(name)[:] = values
            tracker.set_gas(cell.field())  # at the guess
            psic = tracker.psic_accumulator()
            tracker.move(dt, psic)
            beta, drag = psic.sources(mesh.ring_volumes())
            force, sp = semi_implicit_sources(beta, -drag, np.array([[0.0, guess]]), gas_density)
            cell.publish({}, Sources(force, sp))
            cell.solve()  # u′ = (u + Δt particleForce) / (1 + Δt particleSp)
            new = float(cell.field().u_z[0])
            previous, change = change, abs(new - guess)
            guess = new
            scale = max(abs(slip), abs(new))
            if change <= INNER_TOLERANCE * scale or (change >= previous and change <= 1e3 * INNER_TOLERANCE * scale):
                break  # converged, or at the round-off floor (the iteration no longer contracts)
        else:
            raise FoamcoupleError(f"momentum box: the gas iteration did not converge in {MAX_INNER} sweeps")
        gas_u = guess  # the parcels moved in the previous guess, within INNER_TOLERANCE of it
        v, p = momentum()
        times.append((step + 1) * dt)
        gas.append(gas_u)
        particles.append(v)
        total.append(p)
        inner.append(iteration)
    return MomentumBoxResult(np.array(times), np.array(gas), np.array(particles), np.array(total),
                             np.array(inner), phi, tau, tracker.balance.as_dict()["wall_hits"])
