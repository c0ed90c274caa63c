"""The coupled gas ⇄ particle outer loop of a riser (DESIGN §1, §6).

Outer iteration k: simpleFoam from the latest time (two-way: every iteration; one-way: only the first) →
read U, k, epsilon, nut → track (a warm-up, then the averaging window T_avg cut into batches) with
collisions when the scene has them → PSIC sources in semi-implicit form, under-relaxed
``S ← (1 − ω) S_old + ω S_new`` → write ``particleForce``/``particleSp`` (two-way only) and the particle
fields into the latest time directory → convergence test → checkpoint.

PSIC (Crowe's particle-source-in-cell): per cell β = Σ W m_p/τ_p · h / (T_avg V_ring) [kg/m³s] and
β v̄_p = Σ W m_p/τ_p · Δx / (T_avg V_ring) (exact time integral of v_p, so the source is exactly the drag
momentum the parcels exchanged). The gas (kinematic) sees S = particleForce − particleSp·U with
particleForce = β v̄_p / ρ_g and particleSp = β / ρ_g; the implicit part keeps it stable for any Φ.

Convergence: relative L2 changes of gas U (ring-volume weighted, per cell) and of the axial profiles
(cross-section means per row) of alpha.particles between outer iterations, and the source residual: the
axial profile of the new window's drag source against the (relaxed) one the gas was just solved with.
Profiles, not cells, because a cell's Monte Carlo noise would hide a systematic change. Alpha and the source carry Monte Carlo noise: two estimates of the same steady state
differ by about √2 × their standard error, so a change within 2√2 SE (batch means) counts as settled.

Resume: after each outer iteration the tracker state, the sources and the history are checkpointed
atomically; a restart removes time directories newer than the checkpoint and repeats only the interrupted
iteration.
"""

from __future__ import annotations

import csv
import io
import json
import math
import shutil
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from foamcouple import atomic
from foamcouple.collider import Collider
from foamcouple.foam import fields as foam_fields
from foamcouple.foam.runner import GasRunResult, mesh_case, run_simplefoam
from foamcouple.foam.summary import kinematic_pressure_drop
from foamcouple.mesh import AxisymmetricMesh
from foamcouple.physics.drag import STANDARD_GRAVITY
from foamcouple.post.profiles import batch_standard_error
from foamcouple.post.vtk import write_snapshot
from foamcouple.progress import progress_bar
from foamcouple.psic import relax, semi_implicit_sources
from foamcouple.scene import Scene
from foamcouple.timers import PhaseTimers
from foamcouple.tracker import Tracker

BATCHES = 8  # batch means over the averaging window
NOISE_FACTOR = 2.0 * math.sqrt(2.0)  # a change within this many SE of the window mean is noise
HISTORY_COLUMNS = (
    "iteration", "gas_iterations", "gas_converged", "res_p", "res_k", "res_epsilon", "dU", "dalpha",
    "dalpha_noise", "dsource", "dsource_noise", "parcels", "collisions", "collision_subcycles",
    "max_probability", "probabilities_above_1", "t_gas", "t_read", "t_move", "t_sort", "t_collide",
    "t_inject", "t_statistics", "t_write", "wall_time_s",
)


def output_dir(case_dir: Path) -> Path:
    return Path(case_dir) / "postProcessing" / "foamcouple"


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
    beta_velocity: np.ndarray  # (n, 2) radial, axial
    source_batches: np.ndarray  # (B, n) axial drag force density on the gas, per batch
    counters: dict[str, float] = field(default_factory=dict)


def _relative_change(new: np.ndarray, old: np.ndarray | None) -> float:
    """||new - old|| / ||new|| (L2); nan without an old value."""
    if old is None:
        return math.nan
    norm = float(np.linalg.norm(new))
    return float(np.linalg.norm(new - old)) / norm if norm > 0 else 0.0


def _relative_noise(se: np.ndarray, values: np.ndarray) -> float:
    """The relative change two independent estimates with standard error ``se`` typically differ by."""
    norm = float(np.linalg.norm(values))
    return NOISE_FACTOR * float(np.linalg.norm(se)) / norm if norm > 0 else 0.0


class CoupledRun:
    """One coupled riser run in a case directory; :meth:`run` iterates to convergence (resumable)."""

    def __init__(self, scene: Scene, case_dir: Path) -> None:
        self.scene, self.case_dir = scene, Path(case_dir)
        self.out = output_dir(self.case_dir)
        self.mesh = AxisymmetricMesh.from_geometry(scene.geometry)
        self.volumes = self.mesh.ring_volumes()
        self.two_way = scene.coupling.mode == "two-way"
        self.tracker: Tracker | None = None
        self.collider = Collider(scene, self.volumes) if scene.has_collisions else None
        self.iteration = 0
        self.force = np.zeros((self.mesh.n_cells, 3))  # relaxed particleForce [m/s^2]
        self.sp = np.zeros(self.mesh.n_cells)  # relaxed particleSp [1/s]
        self.previous: dict[str, np.ndarray] = {}
        self.history: list[dict] = []
        self.gas_only_dp: float | None = None
        self.wall_time = 0.0
        self.converged = False
        self._warned = False

    # --- checkpoint --------------------------------------------------------------------------
    @property
    def checkpoint_path(self) -> Path:
        return self.out / "checkpoint.npz"

    def _save_checkpoint(self, gas_time: str) -> None:
        arrays = self.tracker.state() | {f"previous_{k}": v for k, v in self.previous.items()}
        arrays |= {"force": self.force, "sp": self.sp}
        meta = {"iteration": self.iteration, "gas_time": gas_time, "gas_only_dp": self.gas_only_dp,
                "wall_time": self.wall_time, "converged": self.converged, "history": self.history}
        buffer = io.BytesIO()
        np.savez(buffer, meta=np.array(json.dumps(meta)), **arrays)
        atomic.write_bytes(self.checkpoint_path, buffer.getvalue())

    def _load_checkpoint(self) -> dict | None:
        if not self.checkpoint_path.is_file():
            return None
        data = np.load(self.checkpoint_path)
        meta = json.loads(str(data["meta"]))
        self.iteration, self.gas_only_dp = meta["iteration"], meta["gas_only_dp"]
        self.wall_time, self.converged, self.history = meta["wall_time"], meta["converged"], meta["history"]
        self.force, self.sp = data["force"], data["sp"]
        self.previous = {k[len("previous_"):]: data[k] for k in data.files if k.startswith("previous_")}
        if self.collider is not None and self.scene.collisions.g0 != "none":
            self.collider.alpha = self.previous.get("alpha")
        self._drop_newer_times(float(meta["gas_time"]))
        return {k: data[k] for k in data.files}

    def _drop_newer_times(self, gas_time: float) -> None:
        """Time directories written after the checkpoint belong to an interrupted iteration."""
        for directory in foam_fields.time_dirs(self.case_dir):
            if float(directory.name) > gas_time:
                shutil.rmtree(directory)
        for processor in self.case_dir.glob("processor*"):
            shutil.rmtree(processor)

    # --- one outer iteration -----------------------------------------------------------------
    def _gas(self, timers: PhaseTimers) -> GasRunResult | None:
        if self.iteration > 0 and not self.two_way:
            return None  # one-way: the gas does not see the particles
        with timers("gas"):
            result = run_simplefoam(self.case_dir, self.scene, progress=sys.stderr.isatty())
        if not result.converged and result.iterations >= self.scene.gas.max_iterations:
            print(f"foamcouple: warning: simpleFoam reached gas.max_iterations={self.scene.gas.max_iterations} "
                  "without meeting residualControl", file=sys.stderr)
        if self.iteration == 0:
            self.gas_only_dp = self.scene.gas.density * kinematic_pressure_drop(self.case_dir)
        return result

    def _tracker(self, gas, restored: dict | None) -> Tracker:
        if self.tracker is None:
            self.tracker = Tracker(self.scene, gas)
            if restored is not None:
                self.tracker.restore(restored)
        else:
            self.tracker.set_gas(gas)
        return self.tracker

    def _track(self, timers: PhaseTimers) -> WindowResult:
        scene, tracker = self.scene, self.tracker
        dt = scene.particles.dt
        tracker.reseed(scene.run.seed + 7919 * self.iteration)
        if self.collider is not None:
            self.collider.reseed(scene.run.seed + 7919 * self.iteration + 1)
            self.collider.reset_counters()
        collide = self.collider.collide if self.collider is not None else None
        warmup = scene.coupling.warmup_time if self.iteration == 0 else scene.coupling.rewarm_time
        warmup_steps = int(round(warmup / dt))
        steps = max(BATCHES, int(round(scene.coupling.averaging_time / dt)))
        per_batch = np.diff(np.linspace(0, steps, BATCHES + 1).round().astype(int))
        statistics, psic = tracker.cell_statistics(), tracker.psic_accumulator()
        alpha_batches, source_batches = [], []
        with progress_bar(f"particles [iteration {self.iteration}]") as bar:
            task = bar.add_task("track", total=warmup_steps + steps)
            for _ in range(warmup_steps):
                tracker.step(dt, collide=collide, timers=timers)
                bar.advance(task)
            if self.collider is not None:
                self.collider.reset_counters()
            for batch_steps in per_batch:
                batch_stats, batch_psic = tracker.cell_statistics(), tracker.psic_accumulator()
                for _ in range(batch_steps):
                    tracker.step(dt, psic=batch_psic, statistics=batch_stats, collide=collide, timers=timers)
                    bar.advance(task)
                alpha_batches.append(batch_stats.result()["volume_fraction"])
                beta, beta_v = batch_psic.beta(self.volumes)
                source_batches.append(beta_v[:, 1] - beta * self._gas_uz)
                statistics.merge(batch_stats)
                psic.merge(batch_psic)
        result = statistics.result()
        beta, beta_v = psic.beta(self.volumes)
        window_time = psic.elapsed
        counters = self.collider.counters() if self.collider is not None else {}
        rate = (self.collider.collisions_per_cell / (window_time * self.volumes) if self.collider is not None
                else np.zeros(self.mesh.n_cells))
        return WindowResult(
            alpha=result["volume_fraction"], alpha_batches=np.array(alpha_batches),
            number_density=result["number_density"], velocity=result["velocity"],
            granular_temperature=result["granular_temperature"], mass_flux=result["mass_flux"],
            collision_rate=rate, beta=beta, beta_velocity=beta_v, source_batches=np.array(source_batches),
            counters=counters,
        )

    def _warn_one_sided(self, window: WindowResult) -> None:
        """nanbu_babovsky undercounts collisions by ~1/N in sub-cycled cells (README, limitations): say so."""
        cycles = window.counters.get("max_sub_cycles", 0)
        if self.scene.collisions.scheme == "nanbu_babovsky" and cycles > 1 and not self._warned:
            print(f"foamcouple: warning: cells needed up to {cycles} collision sub-cycles per step; there the "
                  "one-sided nanbu_babovsky update undercounts collisions by about 1/N (N parcels per cell): "
                  "use collisions.scheme=babovsky_pairs or a smaller particles.dt to check", file=sys.stderr)
            self._warned = True

    def _relax_sources(self, window: WindowResult) -> None:
        force, sp = semi_implicit_sources(window.beta, window.beta_velocity, self.scene.gas.density)
        self.force = relax(self.force, force, self.scene.coupling.relaxation)
        self.sp = relax(self.sp, sp, self.scene.coupling.relaxation)

    def _write_fields(self, window: WindowResult) -> Path:
        time_dir = foam_fields.latest_time_dir(self.case_dir)
        patches = foam_fields.patch_types(self.case_dir)
        velocity = window.velocity.copy()  # (r, theta, z) → Cartesian on the wedge's centre plane: (r, 0, z)
        velocity[:, 1] = 0.0
        particle_fields = {
            "alpha.particles": window.alpha, "U.particles": velocity, "n.particles": window.number_density,
            "Theta.particles": window.granular_temperature, "collisionRate": window.collision_rate,
        }
        if self.two_way:
            particle_fields |= {"particleForce": self.force, "particleSp": self.sp}
        for name, values in particle_fields.items():
            foam_fields.write_cell_field(time_dir, name, values, patches)
        return time_dir

    def _snapshot(self, index: int) -> None:
        cloud = self.tracker.cloud
        velocity = cloud.live("velocity")
        write_snapshot(self.out / "particles", index, self.tracker.time, cloud.live("position"), {
            "velocity": velocity, "speed": np.linalg.norm(velocity, axis=1),
            "diameter": cloud.live("diameter"), "ident": cloud.live("ident").astype(np.float64),
        })

    def _statistics_file(self, window: WindowResult) -> None:
        buffer = io.BytesIO()
        np.savez(buffer, alpha=window.alpha, alpha_batches=window.alpha_batches,
                 number_density=window.number_density, velocity=window.velocity,
                 granular_temperature=window.granular_temperature, mass_flux=window.mass_flux,
                 collision_rate=window.collision_rate, beta=window.beta, beta_velocity=window.beta_velocity,
                 source_batches=window.source_batches)
        atomic.write_bytes(self.out / "statistics.npz", buffer.getvalue())

    def _write_history(self) -> None:
        buffer = io.StringIO()
        writer = csv.DictWriter(buffer, fieldnames=HISTORY_COLUMNS, extrasaction="ignore")
        writer.writeheader()
        writer.writerows(self.history)
        atomic.write_text(self.out / "history.csv", buffer.getvalue())

    def _print_row(self, row: dict) -> None:
        if self.iteration == 1 or len(self.history) == 1:
            print("  it  gasIt  res_p     dU        dalpha    (noise)   dsource   (noise)   parcels  collisions"
                  "  gas[s] move[s] coll[s] write[s]")
        print(f"{row['iteration']:4d} {row['gas_iterations']:6d}  {row['res_p']:.2e}  {row['dU']:.2e}  "
              f"{row['dalpha']:.2e}  {row['dalpha_noise']:.2e}  {row['dsource']:.2e}  {row['dsource_noise']:.2e}  "
              f"{row['parcels']:7d}  {row['collisions']:10.3g}  {row['t_gas']:6.1f}  {row['t_move']:6.1f}  "
              f"{row['t_collide']:6.1f}  {row['t_write']:6.1f}", flush=True)

    def _iterate(self, restored: dict | None) -> None:
        timers = PhaseTimers()
        began = time.perf_counter()
        gas_result = self._gas(timers)
        with timers("read"):
            gas = foam_fields.read_gas_field(self.case_dir, self.scene)
        self._gas_uz = gas.u_z
        self._tracker(gas, restored)
        window = self._track(timers)
        self._warn_one_sided(window)
        rho = self.scene.gas.density
        applied = rho * (self.force[:, 2] - self.sp * gas.u_z)  # the axial source the gas just saw [N/m^3]
        if self.two_way:
            self._relax_sources(window)
        if self.collider is not None and self.scene.collisions.g0 != "none":
            self.collider.alpha = window.alpha  # g0 from the window mean, not the noisy instantaneous alpha
        with timers("write"):
            time_dir = self._write_fields(window)
            self._statistics_file(window)
            self._snapshot(self.iteration)
        gas_u = np.column_stack((gas.u_r, gas.u_z)) * np.sqrt(self.volumes)[:, None]
        alpha, source = self._rows(window.alpha, mean=True), self._rows(window.beta_velocity[:, 1] - window.beta * gas.u_z)
        alpha_se = batch_standard_error(np.array([self._rows(a, mean=True) for a in window.alpha_batches]))
        source_se = batch_standard_error(np.array([self._rows(b) for b in window.source_batches]))
        row = {
            "iteration": self.iteration,
            "gas_iterations": gas_result.iterations if gas_result else 0,
            "gas_converged": gas_result.converged if gas_result else "",
            **{f"res_{k}": (gas_result.residuals.get(k, math.nan) if gas_result else math.nan)
               for k in ("p", "k", "epsilon")},
            "dU": _relative_change(gas_u, self.previous.get("U")),
            "dalpha": _relative_change(alpha, self.previous.get("alpha_rows")),
            "dalpha_noise": _relative_noise(alpha_se, alpha),
            "dsource": _relative_change(source, self._rows(applied)) if self.two_way else math.nan,
            "dsource_noise": _relative_noise(source_se, source),
            "parcels": int(self.tracker.cloud.n),
            "collisions": window.counters.get("collisions", 0.0),
            "collision_subcycles": window.counters.get("sub_cycles", 0),
            "max_probability": window.counters.get("max_probability", 0.0),
            "probabilities_above_1": window.counters.get("probabilities_above_one", 0),
            **{f"t_{phase}": timers.seconds.get(phase, 0.0)
               for phase in ("gas", "read", "move", "sort", "collide", "inject", "statistics", "write")},
        }
        self.previous = {"U": gas_u, "alpha": window.alpha, "alpha_rows": alpha}
        self.wall_time += time.perf_counter() - began
        row["wall_time_s"] = self.wall_time
        self.history.append(row)
        self.iteration += 1
        self.converged = self._converged(row)
        self._write_history()
        self._window = window
        self._save_checkpoint(time_dir.name)
        self._print_row(row)

    def _rows(self, values: np.ndarray, mean: bool = False) -> np.ndarray:
        """Cross-section integral (or mean) per axial row: the axial profile, far less noisy than cells."""
        nz, nr = self.mesh.cells_axial, self.mesh.cells_radial
        volumes = self.volumes.reshape(nz, nr)
        rows = (values.reshape(nz, nr) * volumes).sum(axis=1)
        return rows / volumes.sum(axis=1) if mean else rows

    def _converged(self, row: dict) -> bool:
        tol = self.scene.coupling.tolerance
        if self.iteration < 2:
            return False

        def settled(change: float, noise: float) -> bool:
            return change < tol or change < noise

        gas_settled = (not self.two_way) or row["dU"] < tol
        return gas_settled and settled(row["dalpha"], row["dalpha_noise"]) and (
            (not self.two_way) or settled(row["dsource"], row["dsource_noise"]))

    # --- the run -----------------------------------------------------------------------------
    def run(self) -> dict:
        mesh_case(self.case_dir)
        restored = self._load_checkpoint()
        if restored is not None:
            print(f"foamcouple: resuming {self.case_dir} after outer iteration {self.iteration - 1}")
        while not self.converged and self.iteration < self.scene.coupling.max_iterations:
            self._iterate(restored)
            restored = None
        if restored is not None:  # nothing was left to do: rebuild the state for the summary
            gas = foam_fields.read_gas_field(self.case_dir, self.scene)
            self._gas_uz = gas.u_z
            self._tracker(gas, restored)
        summary = self._summary()
        atomic.write_json(self.out / "coupling.json", summary)
        state = "converged" if self.converged else "NOT converged (coupling.max_iterations reached)"
        print(f"foamcouple: {state} after {self.iteration} outer iterations, {self.wall_time:.0f} s; "
              f"'foamcouple post {self.case_dir}' makes the plots")
        return summary

    def _summary(self) -> dict:
        """The run's counters and the pressure-drop budget (two-way: gas-only drop + solids weight + the
        momentum flux to accelerate them, against the coupled drop)."""
        scene, tracker = self.scene, self.tracker
        balance = tracker.balance
        area = math.pi * self.mesh.radius**2
        holdup = tracker.resident_mass
        injected = balance.injected_mass
        window = self._load_window()
        mass_defect = abs(injected - balance.left_mass - holdup)
        dp_total = scene.gas.density * kinematic_pressure_drop(self.case_dir)
        weight = float(np.sum(window["alpha"] * self.volumes)) * (scene.particles.density - scene.gas.density) \
            * STANDARD_GRAVITY / area
        # solids momentum flux out at the top minus in at the bottom [Pa]
        top = slice((self.mesh.cells_axial - 1) * self.mesh.cells_radial, None)
        vz = window["velocity"][:, 2]
        flux_out = float(np.sum(window["mass_flux"][top] * vz[top] * self.volumes[top]) / np.sum(self.volumes[top]))
        flux_in = scene.particles.mass_flux * scene.particles.velocity
        # drag the particles exert on the gas, per unit riser area [Pa] (positive: it holds the gas back)
        drag_total = float(-np.sum((window["beta_velocity"][:, 1] - window["beta"] * self._gas_uz) * self.volumes)
                           / area)
        counters = balance.as_dict()
        summary = {
            "scene": scene.scene.name,
            "converged": bool(self.converged),
            "outer_iterations": int(self.iteration),
            "coupling_mode": scene.coupling.mode,
            "collisions": scene.collisions.scheme,
            "dp_total_Pa": dp_total,
            "dp_gas_only_Pa": self.gas_only_dp,
            "dp_solids_weight_Pa": weight,
            "dp_solids_acceleration_Pa": flux_out - flux_in,
            "dp_drag_on_gas_Pa": drag_total,
            "solids_holdup_kg": holdup,
            "mass_injected_kg": injected,
            "mass_left_kg": balance.left_mass,
            "mass_balance_error": mass_defect / injected if injected > 0 else 0.0,
            "parcels_lost": int(tracker.outside_count()),
            "parcel_weight": tracker.parcel_weight,
            "parcels_resident": int(tracker.cloud.n),
            "particle_time_s": tracker.time,
            "wall_time_s": self.wall_time,
            "tracker_counters": counters,
        }
        if self.gas_only_dp is not None and self.two_way:
            summary["dp_budget_residual_Pa"] = dp_total - self.gas_only_dp - weight - (flux_out - flux_in)
        if self.two_way:
            summary["drag_budget_residual_Pa"] = drag_total - weight - (flux_out - flux_in)
        return summary

    def _load_window(self):
        return np.load(self.out / "statistics.npz")


def run_coupled(scene: Scene, case_dir: Path) -> dict:
    """``foamcouple run`` for a riser with particles."""
    return CoupledRun(scene, case_dir).run()
