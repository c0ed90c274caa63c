"""What a coupled run writes besides the gas's fields, in its case's output directory: the window's statistics
(``statistics.npz``), the history (``history.csv``), the particle snapshots (``particles/``) and the run's
summary (``coupling.json``), each atomically."""

from __future__ import annotations

import csv
import io
import numpy as np

from foamcouple import atomic
from foamcouple.case import Case
from foamcouple.coupling.window import WindowResult
from foamcouple.snapshots import write_snapshot
from foamcouple.tracker import Tracker

HISTORY_COLUMNS = (
    "iteration", "gas_iterations", "gas_converged", "res_p", "res_k", "res_epsilon", "dU", "dalpha",
    "dalpha_noise", "dsource", "dsource_noise", "parcels", "collisions", "collision_subcycles",
    "max_probability", "probabilities_above_1", "t_gas", "t_read", "t_move", "t_sort", "t_collide",
    "t_inject", "t_statistics", "t_write", "wall_time_s", "dp_total_Pa", "dp_budget_residual_Pa",
    "drag_budget_residual_Pa", "converged",
)


def particle_fields(window: WindowResult) -> dict[str, np.ndarray]:
    """The window's per-cell particle fields as the gas case stores them (velocity on the wedge's centre
    plane: (r, θ, z) → Cartesian (r, 0, z))."""
    velocity = window.velocity.copy()
    velocity[:, 1] = 0.0
    return {
        "alpha.particles": window.alpha, "U.particles": velocity, "n.particles": window.number_density,
        "Theta.particles": window.granular_temperature, "collisionRate": window.collision_rate,
    }


class RunFiles:
    """The files of a coupled run in ``case``."""

    def __init__(self, case: Case) -> None:
        self.case = case

    def statistics(self, window: WindowResult) -> None:
        buffer = io.BytesIO()
        np.savez(buffer, alpha=window.alpha, alpha_batches=window.alpha_batches,
                 number_density=window.number_density, velocity=window.velocity,
                 granular_temperature=window.granular_temperature, mass_flux=window.mass_flux,
                 collision_rate=window.collision_rate, beta=window.beta, gas_force=window.gas_force,
                 gas_velocity=window.gas_velocity,
                 source_batches=window.source_batches, axial_velocity_batches=window.axial_velocity_batches)
        atomic.write_bytes(self.case.statistics_file, buffer.getvalue())

    def snapshot(self, tracker: Tracker, index: int, gas_time: str) -> None:
        """The parcels at the end of outer iteration ``index``, stamped with ``gas_time``: the gas time directory
        :meth:`foamcouple.gas_step.GasStep.publish` wrote this iteration's particle fields (``alpha.particles``
        ...) into, which is also the gas solution the parcels were tracked in (one-way: the one solution of
        iteration 0). ParaView then plays ``case.foam`` and the particle series on one time axis; the particle
        time [s] and the outer iteration are the snapshot's field data ``particle_time`` and ``outer_iteration``."""
        cloud = tracker.cloud
        velocity = cloud.live("velocity")
        write_snapshot(self.case.particles_dir, index, float(gas_time), cloud.live("position"), {
            "velocity": velocity, "speed": np.linalg.norm(velocity, axis=1),
            "diameter": cloud.live("diameter"), "ident": cloud.live("ident").astype(np.float64),
        }, {"particle_time": tracker.time, "outer_iteration": index})

    def history(self, rows: list[dict]) -> None:
        buffer = io.StringIO()
        writer = csv.DictWriter(buffer, fieldnames=HISTORY_COLUMNS, extrasaction="ignore")
        writer.writeheader()
        writer.writerows(rows)
        atomic.write_text(self.case.history_file, buffer.getvalue())

    def summary(self, summary: dict) -> None:
        atomic.write_json(self.case.coupling_file, summary)
