"""Langevin dispersion in the seed riser's own inhomogeneous turbulence: tracers stay uniform, inertial
parcels show the turbophoresis the model predicts, nothing else (issue 9; :mod:`foamcouple.physics.dispersion`).

k(r) and epsilon(r) are the seed riser's converged k-epsilon field at z = 4 m (rounded; T_L falls 65x from
the axis to the wall cell, sigma rises 2.4x), the same in every row, zero mean flow, no gravity, elastic
frictionless walls, Stokes drag (tau_p = rho_p d^2/18 mu). With a stationary fluid seen (<u'_s> = 0 at
uniform concentration, the inertial drift grad(sigma a)) and <v'^2> = sigma^2 a, a = T_L/(T_L + tau_p), a
parcel's zero-flux radial balance is

    n V = D dn/dr,  V = -tau_p d(sigma^2 a)/dr,  D = sigma^2 T_L   =>   n(r) ∝ exp(∫ V/D dr)      (*)

(Reeks 1983's turbophoresis with the model's own variance; -> uniform for tracers). Parcels start
distributed as (*) and must stay so in every ring: at the end the N parcels are independent draws, ring j
holds a binomial count with p_j from (*), and every ring must lie within 3 sigma_j (sigma_j = sqrt(N p_j
(1 - p_j))). The time (0.6 s) is 400 wall-cell T_L and ~10 relaxation times of the wall layer (its
width^2/D), so a wrong near-wall equilibrium shows; the core relaxes more slowly (R^2/D ~ 5 s) and is held
by its start. Before the inertial drift and the mean-slip crossing times, 10 um parcels ended 1.17-1.26x
the mean in the wall ring.
"""

import numpy as np
import pytest

from foamcouple.gas_field import GasField
from foamcouple.mesh import AxisymmetricMesh
from foamcouple.physics.dispersion import lagrangian_time
from foamcouple.scene import Scene
from foamcouple.tracker import Tracker

# the seed riser at z = 4 m, ring by ring from the axis (k [m^2/s^2], epsilon [m^2/s^3])
K = np.array([0.0717, 0.0718, 0.0719, 0.0723, 0.0733, 0.0753, 0.079, 0.0855, 0.0965, 0.1137, 0.1379, 0.1684,
              0.2029, 0.239, 0.2748, 0.3095, 0.3432, 0.3772, 0.4156, 0.4175])
EPSILON = np.array([0.12, 0.121, 0.125, 0.131, 0.142, 0.16, 0.193, 0.25, 0.351, 0.522, 0.795, 1.196, 1.74, 2.448,
                    3.372, 4.643, 6.576, 10.029, 18.018, 44.962])
DENSITY, VISCOSITY, DT, DURATION = 1000.0, 1.8e-5, 0.002, 0.6


def _predicted_density(mesh, tau, r):
    """n(r) of (*), sigma and T_L linear between the cell centres as in the kernel, unnormalised."""
    centres = 0.5 * (mesh.r_faces[1:] + mesh.r_faces[:-1])
    t_l = np.interp(r, centres, lagrangian_time(K, EPSILON))
    variance = np.interp(r, centres, np.sqrt(2.0 * K / 3.0)) ** 2
    drift = -tau * np.gradient(variance * t_l / (t_l + tau), r)
    integrand = drift / (variance * t_l)
    return np.exp(np.concatenate([[0.0], np.cumsum(0.5 * (integrand[1:] + integrand[:-1]) * np.diff(r))]))


@pytest.mark.parametrize("diameter, parcels", [(1e-6, 20_000), (1e-5, 40_000), (4e-5, 40_000)])
def test_parcels_keep_the_predicted_radial_profile(diameter, parcels):
    # Arrange
    scene = Scene().replace(**{"particles.drag": "Stokes", "particles.wall_restitution": 1.0,
                               "particles.wall_friction": 0.0, "collisions.scheme": "off", "run.seed": 11})
    mesh = AxisymmetricMesh.from_geometry(scene.geometry)
    rows = mesh.cells_axial
    uniform = GasField.uniform(mesh, k=1.0, epsilon=1.0, density=1.2, viscosity=VISCOSITY)
    k, epsilon = np.tile(K, rows), np.tile(EPSILON, rows)
    gas = GasField(mesh, uniform.u_r, uniform.u_z, k, epsilon, 0.09 * k**2 / epsilon, 1.2, VISCOSITY)
    tracker = Tracker(scene, gas, parcel_weight=1.0, inject=False, gravity=(0.0, 0.0, 0.0))
    tau = DENSITY * diameter**2 / (18.0 * VISCOSITY)
    r_grid = np.linspace(0.0, mesh.radius - 0.5 * diameter, 20_001)
    cumulative = np.cumsum(_predicted_density(mesh, tau, r_grid) * r_grid)
    rng = np.random.default_rng(5)
    r = np.interp(rng.random(parcels) * cumulative[-1], cumulative, r_grid)
    phi = rng.uniform(0.0, 2.0 * np.pi, parcels)
    start = np.column_stack((r * np.cos(phi), r * np.sin(phi), rng.uniform(1.5, 3.5, parcels)))
    tracker.add_parcels(start, np.zeros((parcels, 3)), diameter=diameter, density=DENSITY)
    # Act
    tracker.run(int(round(DURATION / DT)), DT)
    # Assert
    position = tracker.cloud.live("position")
    counts, _ = np.histogram(np.hypot(position[:, 0], position[:, 1]), bins=mesh.r_faces)
    ring_mass = np.interp(mesh.r_faces, r_grid, cumulative)
    p = np.diff(ring_mass) / cumulative[-1]
    expected = parcels * p
    deviation = (counts - expected) / np.sqrt(expected * (1.0 - p))
    ratio = counts / expected
    assert tracker.cloud.n == parcels
    print(np.round(ratio, 3), np.round(np.abs(deviation).max(), 2))
    assert np.all(np.abs(deviation) < 3.0), np.round(ratio, 3)
