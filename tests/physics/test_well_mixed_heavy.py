"""Heavy parcels stay uniform in uniform turbulence with elastic walls, the wall ring included (issue 30).

The joint (x, v, u'_s) process of a parcel and the fluid velocity it sees has, in homogeneous turbulence, the
stationary density c N(v, u'_s) at uniform c: a specular wall keeps it only if it mirrors the fluid seen with the
parcel, whatever the sign of its normal component (:mod:`foamcouple.physics.wall`). Reflecting only an outward
fluid seen (before issue 30) sent every parcel off the wall with an inward one. Wall ring at the full size
(100 000 parcels, 2-3 s), before -> after: 0.406 mm ``langevin`` 0.888 +- 0.005 (-21 sigma) -> 1.003 +- 0.006,
``eddy`` 0.934 +- 0.007 (-10 sigma) -> 1.005 +- 0.007; 100 um ``langevin`` 0.976 +- 0.005 (-5.3 sigma) -> 0.995
+- 0.005, ``eddy`` 0.947 +- 0.005 (-11 sigma) -> 1.005 +- 0.005; every other ring within 2.6 sigma after. At the
CI size the old rule fails three of the four (0.406 mm -7.6 and -3.8 sigma, 100 um eddy -3.8; 100 um langevin,
whose v and u'_s are half correlated, needs the full size). 1 um tracers (tests/physics/test_well_mixed.py) did not
see it: their u'_s ~ v points outward at every contact.

Set-up: the seed riser's geometry (R = 0.14 m, 20 graded rings, wall ring 4.84 mm), gas at rest, uniform
k = 0.1, epsilon = 0.5 (T_L = 30 ms) as in test_well_mixed.py, no gravity, elastic frictionless walls, no
collisions, rho_p = 1038 as in the seed case, Schiller–Naumann drag: tau_p ~ 0.3 s at 0.406 mm (tau_p/T_L ~ 10),
~ 30 ms at 100 um (~ 1). Parcels start uniform over r <= R - d/2 (a centre cannot come closer to the wall), at
rest, with the fluid seen drawn by the model: a jointly isotropic (v, u'_s) law, which the mirrored wall keeps
uniform in x at every time, not only in the stationary state.

Statistics: each parcel's fraction of the snapshots (every 25 steps over the window, the last second of the run)
spent in ring j, F_ij; the parcels are independent (one-way, no collisions, own random streams), so the ring's
ratio to uniform, mean_i F_ij / p_j with p_j = (r_{j+1}^2 - r_j^2)/(R - d/2)^2 (the wall ring's outer face at
R - d/2), has the standard error std_i F_ij / (p_j sqrt(N)), exact batch means with one parcel a batch. Every
ring within 3 of them. CI: 10 000 parcels, 2 s (window 1-2 s; 2-6 s a case on one idle core, 15 s in all; sigma
1.4-2.1 % in the wall ring); FOAMCOUPLE_FULL=1: 100 000 parcels, 3 s (window 2-3 s; ~10 min in all).
"""

import numpy as np
import pytest

from foamcouple.gas_field import GasField
from foamcouple.mesh import AxisymmetricMesh
from foamcouple.scene import Scene
from foamcouple.tracker import Tracker
from tests.physics.box_common import FULL

pytestmark = pytest.mark.slow

K, EPSILON, DT, DENSITY = 0.1, 0.5, 0.002, 1038.0
PARCELS, DURATION = (100_000, 3.0) if FULL else (10_000, 2.0)
WINDOW, SNAPSHOT_STEPS = 1.0, 25


def ring_occupancy(model: str, diameter: float, parcels: int, duration: float, seed: int = 1):
    """(ratio to uniform, its standard error) per ring over the last WINDOW s, and the tracker."""
    scene = Scene().replace(**{"dispersion.model": model, "dispersion.lifetime": "fixed",
                               "particles.wall_restitution": 1.0, "particles.wall_friction": 0.0,
                               "collisions.scheme": "off", "run.seed": seed})
    mesh = AxisymmetricMesh.from_geometry(scene.geometry)
    tracker = Tracker(scene, GasField.uniform(mesh, u_z=0.0, k=K, epsilon=EPSILON), parcel_weight=1.0,
                      inject=False, gravity=(0.0, 0.0, 0.0))
    rng = np.random.default_rng(seed + 100)
    r_wall = mesh.radius - 0.5 * diameter
    r, phi = r_wall * np.sqrt(rng.random(parcels)), rng.uniform(0.0, 2.0 * np.pi, parcels)
    start = np.column_stack((r * np.cos(phi), r * np.sin(phi), rng.uniform(1.0, 4.0, parcels)))
    tracker.add_parcels(start, np.zeros((parcels, 3)), diameter=diameter, density=DENSITY)
    edges = mesh.r_faces.copy()
    edges[-1] = r_wall
    p = np.diff(edges**2) / r_wall**2
    occupancy = np.zeros((parcels, len(p)))
    tracker.run(int(round((duration - WINDOW) / DT)), DT)
    snapshots = int(round(WINDOW / DT)) // SNAPSHOT_STEPS
    for _ in range(snapshots):
        tracker.run(SNAPSHOT_STEPS, DT)
        position = tracker.cloud.live("position")
        ring = np.searchsorted(edges, np.hypot(position[:, 0], position[:, 1]), side="right") - 1
        occupancy[tracker.cloud.live("ident"), np.clip(ring, 0, len(p) - 1)] += 1.0
    occupancy /= snapshots
    ratio = occupancy.mean(axis=0) / p
    return ratio, occupancy.std(axis=0, ddof=1) / (p * np.sqrt(parcels)), tracker


@pytest.mark.parametrize("model", ["langevin", "eddy"])
@pytest.mark.parametrize("diameter", [4.06e-4, 1e-4])
def test_heavy_parcels_stay_uniform_in_every_ring_with_elastic_walls(model, diameter):
    # Arrange, Act
    ratio, error, tracker = ring_occupancy(model, diameter, PARCELS, DURATION)
    # Assert
    assert tracker.cloud.n == PARCELS and tracker.balance.counters[4] > 0.2 * PARCELS  # all stayed; walls were hit
    deviation = (ratio - 1.0) / error
    assert np.all(np.abs(deviation) < 3.0), (f"wall ring {ratio[-1]:.3f} +- {error[-1]:.3f}; rings "
                                             f"{np.round(ratio, 3).tolist()}, sigma {np.round(deviation, 1).tolist()}")
