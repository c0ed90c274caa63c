"""The DSMC collision stage of a particle step on the riser, as the tracker calls it: ``collider.collide(cloud, dt)``.

It holds what persists between steps — the scene's collision model, the ring volumes the number densities
refer to, the random stream (seed and step number), the counters and the real collisions per cell — and
calls the kernel :func:`foamcouple.backends.numba.collide.collide` on the sorted cloud.
"""

from __future__ import annotations

import numpy as np

from foamcouple.backends.numba.collide import CollideWorkspace, CollisionCounters, collide
from foamcouple.cloud import Cloud
from foamcouple.scene import Scene


class Collider:
    def __init__(self, scene: Scene, cell_volumes: np.ndarray) -> None:
        self.model = scene.collisions
        self.cell_volumes = np.ascontiguousarray(cell_volumes, dtype=float)
        self.seed = scene.run.seed
        self.step = 0
        self.alpha: np.ndarray | None = None  # time-averaged alpha for g0 (None: the instantaneous one)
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
            cell_collisions=self.collisions_per_cell, workspace=self.workspace,
        )
        self.step += 1
        self.totals.merge(counters)
        return counters

    def counters(self) -> dict[str, float]:
        return self.totals.as_dict()
