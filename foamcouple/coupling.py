"""The coupled gas ⇄ particle outer loop of a riser (DESIGN §1, §6).

Outer iteration k: simpleFoam from the latest time (two-way: every iteration; one-way: only the first) →
read U, k, epsilon, nut → track (a warm-up, then the averaging window T_avg cut into batches) with
collisions when the scene has them → PSIC sources in semi-implicit form, under-relaxed
``S ← (1 − ω) S_old + ω S_new`` → write ``particleForce``/``particleSp`` (two-way only) and the particle
fields into the latest time directory → convergence test → checkpoint.

PSIC (Crowe's particle-source-in-cell): per cell β = Σ W m_p/τ_p · h / (T_avg V_ring) [kg/m³s] and the force
density on the gas F = −Σ (W m_p Δv − W m_p a h) / (T_avg V_ring), exactly the momentum the gas gave the parcels
along their paths (fluctuation seen included). The gas (kinematic) sees S = particleForce − particleSp·U with
particleForce = (F + β_t U_seen)/ρ_g and particleSp = β_t/ρ_g, β_t the residence-limited drag coefficient
(:mod:`foamcouple.psic`); the implicit part keeps it stable for any Φ.

Convergence (:mod:`foamcouple.convergence`): the changes of gas U, of the axial alpha profile and of the
drag source between outer iterations, the source's Monte Carlo noise and the pressure and drag budgets
(:mod:`foamcouple.post.budget`, passed in as ``budget``: this module does not import ``post``); a run that
ends without meeting them says which test failed and what to do, and ``foamcouple run`` exits with 3.

Resume: after each outer iteration the tracker state, the sources and the history are checkpointed
atomically; a restart removes time directories newer than the checkpoint and repeats only the interrupted
iteration.
"""

from __future__ import annotations

import csv
import io
import math
import sys
import time
import warnings
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from foamcouple import atomic, resume
from foamcouple.batch_means import batch_standard_error
from foamcouple.collider import Collider, ring_one_sided_bias_warning
from foamcouple.convergence import Verdict, judge, relative_change, relative_noise
from foamcouple.errors import FoamcoupleError
from foamcouple.foam import fields as foam_fields
from foamcouple.foam.casedir import latest_time_dir, output_dir, patch_types, time_dirs
from foamcouple.foam.runner import GasRunResult, check_mesh_matches, mesh_case, run_simplefoam
from foamcouple.foam.summary import kinematic_pressure_drop
from foamcouple.mesh import AxisymmetricMesh
from foamcouple.progress import progress_bar
from foamcouple.psic import relax, residence_limited_coefficient, semi_implicit_sources
from foamcouple.scene import Scene
from foamcouple.snapshots import write_snapshot
from foamcouple.timers import PhaseTimers
from foamcouple.tracker import Tracker

BATCHES = 8  # batch means over the averaging window
YPLUS_RANGE = (30, 300)  # where standard wall functions hold
DILUTE_LIMIT = 0.05  # alpha above which a gas without (1 - alpha) and g0 = none are out of their range
HISTORY_COLUMNS = (
    "iteration", "gas_iterations", "gas_converged", "res_p", "res_k", "res_epsilon", "dU", "dalpha",
    "dalpha_noise", "dsource", "dsource_noise", "parcels", "collisions", "collision_subcycles",
    "max_probability", "probabilities_above_1", "t_gas", "t_read", "t_move", "t_sort", "t_collide",
    "t_inject", "t_statistics", "t_write", "wall_time_s", "dp_total_Pa", "dp_budget_residual_Pa",
    "drag_budget_residual_Pa", "converged",
)

#: ``pressure_budget(mesh, scene, alpha, mass_flux, axial_velocity, axial_gas_force, dp_total, dp_gas_only)
#: -> dict`` of :mod:`foamcouple.post.budget` (the momentum budgets the convergence test reads) [Pa].
BudgetFunction = Callable[..., dict]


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
    counters: dict[str, float] = field(default_factory=dict)


class CoupledRun:
    """One coupled riser run in a case directory; :meth:`run` iterates to convergence (resumable)."""

    def __init__(self, scene: Scene, case_dir: Path, *, budget: BudgetFunction) -> None:
        self.scene, self.case_dir = scene, Path(case_dir)
        self.pressure_budget = budget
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
        self.verdict = Verdict({"alpha": "no outer iteration yet"})
        self.budget: dict | None = None
        self._warned = self._warned_dense = self._warned_dt = False

    # --- checkpoint --------------------------------------------------------------------------
    @property
    def checkpoint_path(self) -> Path:
        return self.out / "checkpoint.npz"

    def _save_checkpoint(self, gas_time: str) -> None:
        arrays = self.tracker.state() | {f"previous_{k}": v for k, v in self.previous.items()}
        arrays |= {"force": self.force, "sp": self.sp}
        meta = {"iteration": self.iteration, "gas_time": gas_time, "gas_only_dp": self.gas_only_dp,
                "wall_time": self.wall_time, "converged": self.converged, "history": self.history,
                "failed": self.verdict.failed, "budget": self.budget,
                "fingerprint": resume.scene_fingerprint(self.scene)}
        resume.write_checkpoint(self.checkpoint_path, meta, arrays)
        resume.end_iteration(self.out)

    def _load_checkpoint(self) -> dict | None:
        """The validated checkpoint's arrays (None without one), after removing what an interrupted
        iteration left; a case with coupled results but no checkpoint is refused (:mod:`foamcouple.resume`)."""
        names = set(Tracker.state_names()) | {"force", "sp"}
        loaded = resume.read_checkpoint(self.checkpoint_path, self.case_dir, fingerprint=resume.scene_fingerprint(
            self.scene), n_cells=self.mesh.n_cells, array_names=names, n_rows=self.mesh.cells_axial)
        if loaded is None:
            resume.refuse_orphan_results(self.case_dir)
            resume.clean_interrupted(self.case_dir, self.out, time_dirs(self.case_dir)[0].name)
            return None
        meta, data = loaded
        self.iteration, self.gas_only_dp = meta["iteration"], meta["gas_only_dp"]
        self.wall_time, self.converged, self.history = meta["wall_time"], meta["converged"], meta["history"]
        self.verdict, self.budget = Verdict(meta["failed"]), meta["budget"]
        self.force, self.sp = data["force"], data["sp"]
        self.previous = {k[len("previous_"):]: v for k, v in data.items() if k.startswith("previous_")}
        if self.collider is not None and self.scene.collisions.g0 != "none":
            self.collider.alpha = self.previous.get("alpha")
        resume.clean_interrupted(self.case_dir, self.out, meta["gas_time"])
        return data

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

    def _check_wall_cells(self, gas) -> None:
        """Warn when the wall cells' y+ (from the wall functions' u_tau = C_mu^{1/4} k^{1/2}) leaves 30-300
        over more than the first and last tenth of the riser (the log law the wall functions assume)."""
        if self.scene.gas.model != "kEpsilon":
            return
        mesh = self.mesh
        nr = mesh.cells_radial
        y = mesh.radius - 0.5 * (mesh.r_faces[-1] + mesh.r_faces[-2])
        u_tau = self.scene.dispersion.C_mu**0.25 * np.sqrt(np.maximum(gas.k[nr - 1::nr], 0.0))
        low, high = np.percentile(y * u_tau / self.scene.gas.kinematic_viscosity, [10, 90])
        if low < YPLUS_RANGE[0] or high > YPLUS_RANGE[1]:
            warnings.warn(f"wall-cell y+ spans {low:.3g}-{high:.3g} (10-90 % of the rows), outside the "
                          f"{YPLUS_RANGE[0]}-{YPLUS_RANGE[1]} the wall functions assume: change "
                          "geometry.cells_radial or geometry.radial_grading", stacklevel=2)

    def _tracker(self, gas, restored: dict | None) -> Tracker:
        if self.tracker is None:
            self._check_wall_cells(gas)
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
                _, drag = batch_psic.sources(self.volumes)
                source_batches.append(-drag[:, 1])
                statistics.merge(batch_stats)
                psic.merge(batch_psic)
        result = statistics.result()
        tracker.update_mean_slip(statistics)
        beta, drag = psic.sources(self.volumes)
        window_time = psic.elapsed
        counters = self.collider.counters() if self.collider is not None else {}
        rate = (self.collider.collisions_per_cell / (window_time * self.volumes) if self.collider is not None
                else np.zeros(self.mesh.n_cells))
        return WindowResult(
            alpha=result["volume_fraction"], alpha_batches=np.array(alpha_batches),
            number_density=result["number_density"], velocity=result["velocity"],
            granular_temperature=result["granular_temperature"], mass_flux=result["mass_flux"],
            collision_rate=rate, beta=beta, gas_force=-drag,
            gas_velocity=np.column_stack((tracker.gas.u_r, tracker.gas.u_z)), source_batches=np.array(source_batches),
            counters=counters,
        )

    def _warn_one_sided(self, window: WindowResult) -> None:
        """nanbu_babovsky's one-sided updates undercount collisions where parcels stay long in dense cells
        (:func:`foamcouple.collider.ring_one_sided_bias_warning`): say so once."""
        if self._warned or self.collider is None:
            return
        collisions = self.scene.collisions
        warning = ring_one_sided_bias_warning(
            collisions.scheme, self.mesh, self.tracker.parcel_weight, window.number_density, window.collision_rate,
            window.granular_temperature, window.velocity, alpha=window.alpha, restitution=collisions.restitution)
        if warning:
            print(warning, file=sys.stderr)
            self._warned = True

    def _check_range(self, window: WindowResult) -> None:
        """Guards (issue 9): alpha beyond the model's range warns, beyond collisions.alpha_max stops the run;
        a time step longer than a cell crossing warns (statistics and sources are path integrals, but the gas
        and the collisions are sampled once per step)."""
        scene = self.scene
        alpha_max = float(np.max(window.alpha))
        if alpha_max > scene.collisions.alpha_max:
            raise FoamcoupleError(f"cells reached alpha = {alpha_max:.3g} > collisions.alpha_max = "
                                  f"{scene.collisions.alpha_max:g}: lower particles.mass_flux")
        inlet = scene.particles.mass_flux / (scene.particles.density * max(scene.particles.velocity, 1e-300))
        if max(alpha_max, inlet) > DILUTE_LIMIT and not self._warned_dense:
            warnings.warn(f"alpha reaches {max(alpha_max, inlet):.3g} (inlet {inlet:.3g}), above {DILUTE_LIMIT:g}: "
                          "the gas does not see (1 - alpha) and collisions.g0 = "
                          f"'{scene.collisions.g0}'; lower particles.mass_flux or set collisions.g0", stacklevel=2)
            self._warned_dense = True
        dz = self.mesh.length / self.mesh.cells_axial
        crossing = dz / max(float(np.max(np.abs(window.velocity[:, 2]))), 1e-300)
        if scene.particles.dt > crossing and not self._warned_dt:
            warnings.warn(f"particles.dt = {scene.particles.dt:g} s exceeds the shortest cell crossing time "
                          f"dz/|v_p| = {crossing:.3g} s: lower particles.dt", stacklevel=2)
            self._warned_dt = True

    def _relax_sources(self, window: WindowResult) -> None:
        coefficient = residence_limited_coefficient(window.beta, window.alpha, self.scene.particles.density,
                                                    window.velocity[:, 2], self.mesh.length / self.mesh.cells_axial)
        force, sp = semi_implicit_sources(coefficient, window.gas_force, window.gas_velocity, self.scene.gas.density)
        self.force = relax(self.force, force, self.scene.coupling.relaxation)
        self.sp = relax(self.sp, sp, self.scene.coupling.relaxation)

    def _write_fields(self, window: WindowResult) -> Path:
        time_dir = latest_time_dir(self.case_dir)
        patches = patch_types(self.case_dir)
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
                 collision_rate=window.collision_rate, beta=window.beta, gas_force=window.gas_force,
                 gas_velocity=window.gas_velocity,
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
        resume.begin_iteration(self.out, self.iteration, latest_time_dir(self.case_dir).name)
        gas_result = self._gas(timers)
        with timers("read"):
            gas = foam_fields.read_gas_field(self.case_dir, self.scene)
        self._tracker(gas, restored)
        window = self._track(timers)
        self._warn_one_sided(window)
        self._check_range(window)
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
        alpha, source = self._rows(window.alpha, mean=True), self._rows(window.gas_force[:, 1])
        alpha_se = batch_standard_error(np.array([self._rows(a, mean=True) for a in window.alpha_batches]))
        source_se = batch_standard_error(np.array([self._rows(b) for b in window.source_batches]))
        row = {
            "iteration": self.iteration,
            "gas_iterations": gas_result.iterations if gas_result else 0,
            "gas_converged": gas_result.converged if gas_result else "",
            **{f"res_{k}": (gas_result.residuals.get(k, math.nan) if gas_result else math.nan)
               for k in ("p", "k", "epsilon")},
            "dU": relative_change(gas_u, self.previous.get("U")),
            "dalpha": relative_change(alpha, self.previous.get("alpha_rows")),
            "dalpha_noise": relative_noise(alpha_se, alpha),
            "dsource": relative_change(source, self._rows(applied)) if self.two_way else math.nan,
            "dsource_noise": relative_noise(source_se, source),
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
        self.budget = self._budget(window)
        row |= {key: self.budget.get(key, math.nan) for key in ("dp_total_Pa", "dp_budget_residual_Pa",
                                                                  "drag_budget_residual_Pa")}
        self.verdict = judge(row, iteration=self.iteration, two_way=self.two_way,
                             tolerance=self.scene.coupling.tolerance, budget=self.budget if self.two_way else None)
        self.converged = self.verdict.converged
        row["converged"] = self.converged
        self.history.append(row)
        self.iteration += 1
        self._write_history()
        self._save_checkpoint(time_dir.name)
        self._print_row(row)

    def _rows(self, values: np.ndarray, mean: bool = False) -> np.ndarray:
        """Cross-section integral (or mean) per axial row: the axial profile, far less noisy than cells."""
        nz, nr = self.mesh.cells_axial, self.mesh.cells_radial
        volumes = self.volumes.reshape(nz, nr)
        rows = (values.reshape(nz, nr) * volumes).sum(axis=1)
        return rows / volumes.sum(axis=1) if mean else rows

    def _budget(self, window: WindowResult) -> dict:
        """The momentum budgets of the window against the gas solved at this outer iteration [Pa]."""
        dp_total = self.scene.gas.density * kinematic_pressure_drop(self.case_dir)
        budget = self.pressure_budget(self.mesh, self.scene, window.alpha, window.mass_flux, window.velocity[:, 2],
                                      window.gas_force[:, 1], dp_total, self.gas_only_dp if self.two_way else None)
        if not self.two_way:
            budget.pop("drag_budget_residual_Pa")
        return budget

    # --- the run -----------------------------------------------------------------------------
    def run(self, *, restart: bool = False) -> dict:
        """Iterate to convergence or ``coupling.max_iterations``; the summary's ``converged`` says which,
        ``convergence_failures`` what failed. ``restart``: move the previous results aside and start over."""
        with resume.RunLock(self.out, self.case_dir):
            return self._run(restart)

    def _run(self, restart: bool) -> dict:
        mesh_case(self.case_dir)
        check_mesh_matches(self.case_dir, self.mesh)
        if restart:
            resume.restart(self.case_dir, self.out)
        restored = self._load_checkpoint()
        if restored is not None:
            print(f"foamcouple: resuming {self.case_dir} after outer iteration {self.iteration - 1}")
        while not self.converged and self.iteration < self.scene.coupling.max_iterations:
            self._iterate(restored)
            restored = None
        if restored is not None:  # nothing was left to do: rebuild the state for the summary
            self._tracker(foam_fields.read_gas_field(self.case_dir, self.scene), restored)
            self._write_history()  # from the checkpoint: a lost or damaged history.csv comes back as it was
        summary = self._summary()
        atomic.write_json(self.out / "coupling.json", summary)
        if self.converged:
            print(f"foamcouple: converged after {self.iteration} outer iterations, {self.wall_time:.0f} s; "
                  f"'foamcouple post {self.case_dir}' makes the plots")
        else:
            print(f"foamcouple: NOT converged after {self.iteration} outer iterations (coupling.max_iterations = "
                  f"{self.scene.coupling.max_iterations}), {self.wall_time:.0f} s: {self.verdict.advice()}",
                  file=sys.stderr)
        return summary

    def _summary(self) -> dict:
        """The run's counters, its convergence verdict and the momentum budgets (:mod:`foamcouple.post.budget`)."""
        scene, tracker = self.scene, self.tracker
        balance = tracker.balance
        holdup = tracker.resident_mass
        injected = balance.injected_mass
        mass_defect = abs(injected - balance.left_mass - holdup)
        summary = {
            "scene": scene.scene.name,
            "converged": bool(self.converged),
            "convergence_failures": dict(self.verdict.failed),
            "outer_iterations": int(self.iteration),
            "coupling_mode": scene.coupling.mode,
            "collisions": scene.collisions.scheme,
            "dispersion": scene.dispersion.model,
            **(self.budget or {}),
            "dp_gas_only_Pa": self.gas_only_dp,
            "solids_holdup_kg": holdup,
            "mass_injected_kg": injected,
            "mass_left_kg": balance.left_mass,
            "mass_balance_error": mass_defect / injected if injected > 0 else 0.0,
            "parcels_lost": int(tracker.outside_count()),
            "parcel_weight": tracker.parcel_weight,
            "parcels_resident": int(tracker.cloud.n),
            "particle_time_s": tracker.time,
            "wall_time_s": self.wall_time,
            "tracker_counters": balance.as_dict(),
        }
        return summary


def run_coupled(scene: Scene, case_dir: Path, *, budget: BudgetFunction, restart: bool = False) -> dict:
    """``foamcouple run`` for a riser with particles (``budget``: :func:`foamcouple.post.budget.pressure_budget`,
    which :func:`foamcouple.verbs.run` passes)."""
    return CoupledRun(scene, case_dir, budget=budget).run(restart=restart)
