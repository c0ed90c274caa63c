"""One averaging window of the coupled loop: warm-up, then T_avg cut into batches, with collisions when the
scene has them; the per-cell results and the PSIC sums of the window (DESIGN §6). Its progress (a bar in
simulated seconds, or lines off a terminal) goes to the run's report."""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np

from foamcouple.collider import Collider
from foamcouple.progress import RunReport
from foamcouple.scene import Scene
from foamcouple.timers import PhaseTimers
from foamcouple.tracker import Tracker

BATCHES = 8  # batch means over the averaging window


@dataclass
class WindowResult:
    """Per-cell results of one averaging window (arrays indexed by cell id)."""

    alpha: np.ndarray
    alpha_batches: np.ndarray
    number_density: np.ndarray
    velocity: np.ndarray  # (n, 3) radial, circumferential, axial
    granular_temperature: np.ndarray
    mass_flux: np.ndarray
    collision_rate: np.ndarray  # real binary collisions per unit volume and time
    beta: np.ndarray
    gas_force: np.ndarray  # (n, 2) radial, axial force density of the particles on the gas [N/m^3]
    gas_velocity: np.ndarray  # (n, 2) radial, axial gas velocity the parcels were tracked in [m/s]
    source_batches: np.ndarray  # (B, n) axial drag force density on the gas, per batch
    axial_velocity_batches: np.ndarray  # (B, n) mean axial particle velocity, per batch
    counters: dict[str, float] = field(default_factory=dict)
    wall_impulse: float = 0.0  # axial momentum the walls took from the particles over the window [kg m/s]
    window_time: float = 0.0  # the averaging window's length [s]
    work_power: np.ndarray | None = None  # (n, 2) drag-work densities P_f, P_s (turbulence modulation) [W/m^3]


def track_window(scene: Scene, tracker: Tracker, collider: Collider | None, volumes: np.ndarray, iteration: int,
                 timers: PhaseTimers, report: RunReport | None = None) -> WindowResult:
    """Reseed, warm up (``coupling.warmup_time`` at iteration 0, ``rewarm_time`` later) and average over
    ``coupling.averaging_time`` in :data:`BATCHES` batches; the progress told to ``report`` (default: the
    console)."""
    report = report if report is not None else RunReport()
    dt = scene.particles.dt
    tracker.reseed(scene.run.seed + 7919 * iteration)
    if collider is not None:
        collider.reseed(scene.run.seed + 7919 * iteration + 1)
        collider.reset_counters()
    collide = collider.collide if collider is not None else None
    warmup = scene.coupling.warmup_time if iteration == 0 else scene.coupling.rewarm_time
    warmup_steps = int(round(warmup / dt))
    steps = max(BATCHES, int(round(scene.coupling.averaging_time / dt)))
    per_batch = np.diff(np.linspace(0, steps, BATCHES + 1).round().astype(int))
    statistics, psic = tracker.cell_statistics(), tracker.psic_accumulator()
    alpha_batches, source_batches, velocity_batches = [], [], []
    report.note(f"tracking started: {warmup_steps} warm-up and {steps} averaging steps of {dt:g} s, "
                f"{tracker.cloud.n} parcels resident")
    began = time.perf_counter()
    done = 0  # steps; the bar counts simulated seconds, done * dt (so the last is the total exactly)
    with report.task("particles", (warmup_steps + steps) * dt, unit="s") as task:
        for _ in range(warmup_steps):
            tracker.step(dt, collide=collide, timers=timers)
            done += 1
            task.update(done * dt)
        if collider is not None:
            collider.reset_counters()
        impulse_before = tracker.balance.as_dict()["wall_axial_impulse"]
        for batch_steps in per_batch:
            batch_stats, batch_psic = tracker.cell_statistics(), tracker.psic_accumulator()
            for _ in range(batch_steps):
                tracker.step(dt, psic=batch_psic, statistics=batch_stats, collide=collide, timers=timers)
                done += 1
                task.update(done * dt)
            batch_result = batch_stats.result()
            alpha_batches.append(batch_result["volume_fraction"])
            velocity_batches.append(batch_result["velocity"][:, 2])
            _, drag = batch_psic.sources(volumes)
            source_batches.append(-drag[:, 1])
            statistics.merge(batch_stats)
            psic.merge(batch_psic)
    wall_impulse = tracker.balance.as_dict()["wall_axial_impulse"] - impulse_before
    report.note(f"tracking finished: {tracker.cloud.n} parcels resident, {time.perf_counter() - began:.1f} s")
    result = statistics.result()
    tracker.update_mean_slip(result)
    tracker.update_volume_fraction(result)
    beta, drag = psic.sources(volumes)
    window_time = psic.elapsed
    counters = collider.counters() if collider is not None else {}
    rate = (collider.collisions_per_cell / (window_time * volumes) if collider is not None
            else np.zeros(len(volumes)))
    return WindowResult(
        alpha=result["volume_fraction"], alpha_batches=np.array(alpha_batches),
        number_density=result["number_density"], velocity=result["velocity"],
        granular_temperature=result["granular_temperature"], mass_flux=result["mass_flux"],
        collision_rate=rate, beta=beta, gas_force=-drag,
        gas_velocity=np.column_stack((tracker.gas.u_r, tracker.gas.u_z)), source_batches=np.array(source_batches),
        axial_velocity_batches=np.array(velocity_batches), counters=counters, work_power=psic.work_power(volumes),
        wall_impulse=wall_impulse, window_time=window_time,
    )
