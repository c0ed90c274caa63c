"""The one particle problem every benchmark runs (PyClaw's habit: a setup that returns, does not run).

The seed riser (D = 0.28 m, 20 radial cells graded as ``scene.Geometry``'s defaults, axial cells 25 mm high)
made taller with the parcel count so that there are ~20 parcels per cell at every size:
``cells_axial = parcels / (20 * 20)``, ``length = 0.025 m * cells_axial`` (each parcel does the same work at
every size, so the O(N) check compares like with like). Parcels of the seed (406 um, 1038 kg/m^3, weight from
the seed's 30 kg/m^2 s), uniform over the volume, rising at u_g - v_t with a 0.1 m/s spread (so collisions
happen); dt = 2 ms, the default wall, dispersion (DISPERSION, ``langevin``) and collision (FULL_STEP_SCHEME,
``babovsky_pairs``) models, read from ``Scene()`` so that the bench follows the scene's defaults; no
injection. The timing loop (``bench/measure.py``) shuffles the parcels before timing (SPARTA's habit).

Gas: an analytic surrogate of the seed riser's k-epsilon solution (fitted to the radial profiles at mid-height
of a converged coupled seed-riser run): u_z = 8.3 (1 - 0.2 x^12), k = 0.095 + 0.41 (x/0.983)^80,
epsilon = 0.21 + 0.6 x^4 + 60 (x/0.983)^60 with x = r/R. Its interaction time min(t_e, t_r) at the terminal
slip (1.69 m/s) is 14 ms on the axis, falls below dt = 2 ms for r/R > 0.92 (as in that run's field) and is
~0.55 ms in the two wall cells. Pieces of the move per parcel-step (the kernel's SUBSTEPS counter, measured at
1e5 parcels on the code of issue 13's start): ``langevin`` 4.43 (its pieces are capped by fractions of T_L +
tau_p and T_perp, short near the wall), no eddies; ``eddy`` 2.45, with 0.73 new eddies; ``off`` (drag
only) cuts only at faces and walls.
"""

from __future__ import annotations

import numpy as np

from foamcouple.backends.numba import set_threads
from foamcouple.cloud import INTEGERS, SCALARS, VECTORS
from foamcouple.collider import Collider
from foamcouple.gas_field import GasField
from foamcouple.mesh import AxisymmetricMesh
from foamcouple.physics.collision import COLLISION_SCHEMES
from foamcouple.physics.drag import drag_model, terminal_velocity
from foamcouple.scene import Scene
from foamcouple.tracker import Tracker

PARCELS_PER_CELL = 20
CELL_HEIGHT = 0.025  # m, the seed riser's 5 m / 200 cells
DT = 0.002  # s
VELOCITY_SPREAD = 0.1  # m/s, the granular fluctuation given to every parcel
#: the collision schemes that run a kernel, in their kernel-code order (nanbu_babovsky, babovsky_pairs, ntc)
SCHEMES = tuple(sorted(COLLISION_SCHEMES.codes(), key=COLLISION_SCHEMES.codes().get))
#: the full step's models: the scene's defaults (what ``foamcouple run`` takes unless told otherwise)
DISPERSION = Scene().dispersion.model
FULL_STEP_SCHEME = Scene().collisions.scheme


def scaled_scene(parcels: int, threads: int, *, dispersion: str = DISPERSION, scheme: str = FULL_STEP_SCHEME) -> Scene:
    """The seed scene on a riser ``parcels / 400`` cells tall (module docstring)."""
    cells_axial = max(1, round(parcels / (PARCELS_PER_CELL * Scene().geometry.cells_radial)))
    return Scene().replace(**{
        "geometry.cells_axial": cells_axial, "geometry.length": CELL_HEIGHT * cells_axial,
        "run.threads": threads, "particles.parcels": parcels, "particles.dt": DT,
        "dispersion.model": dispersion, "collisions.scheme": scheme,
    })


def surrogate_gas(mesh: AxisymmetricMesh, gas_density: float, viscosity: float) -> GasField:
    """The seed riser's k-epsilon field as radial profiles, the same at every height (module docstring)."""
    r, _ = mesh.cell_centres_rz()
    x = r / mesh.radius
    u_z = 8.3 * (1.0 - 0.2 * x**12)
    k = 0.095 + 0.41 * (x / 0.983) ** 80
    epsilon = 0.21 + 0.6 * x**4 + 60.0 * (x / 0.983) ** 60
    return GasField(mesh, np.zeros_like(r), u_z, k, epsilon, 0.09 * k**2 / epsilon, gas_density, viscosity)


def build(parcels: int, threads: int, *, dispersion: str = DISPERSION, scheme: str = FULL_STEP_SCHEME,
          seed: int = 1) -> tuple[Tracker, Collider]:
    """Tracker (``parcels`` placed, no injection) and collider on the scaled seed riser (module docstring)."""
    scene = scaled_scene(parcels, threads, dispersion=dispersion, scheme=scheme)
    set_threads(threads)  # a measurement is where a run starts
    mesh = AxisymmetricMesh.from_geometry(scene.geometry)
    gas = surrogate_gas(mesh, scene.gas.density, scene.gas.viscosity)
    tracker = Tracker(scene, gas, inject=False, threads=threads)
    p = scene.particles
    rng = np.random.default_rng(seed)
    radius = (mesh.radius - p.diameter) * np.sqrt(rng.random(parcels))
    phi = rng.uniform(0.0, 2.0 * np.pi, parcels)
    position = np.column_stack((radius * np.cos(phi), radius * np.sin(phi), rng.uniform(0.0, mesh.length, parcels)))
    cell = mesh.locate(radius, position[:, 2])
    v_t = terminal_velocity(drag_model(p.drag), p.diameter, p.density, gas.density, gas.viscosity)
    velocity = VELOCITY_SPREAD * rng.standard_normal((parcels, 3))
    velocity[:, 2] += gas.u_z[cell] - v_t
    tracker.add_parcels(position, velocity)
    return tracker, Collider(scene, mesh.ring_volumes())


def shuffle(tracker: Tracker, seed: int) -> None:
    """Put the parcels in random slot order (SPARTA disorders particles before timing)."""
    c = tracker.cloud
    order = np.random.default_rng(seed).permutation(c.n)
    for name in (*VECTORS, *SCALARS, *INTEGERS):
        array = getattr(c, name)
        array[: c.n] = array[order]
