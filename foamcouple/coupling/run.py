"""The outer-iteration loop of the coupled run and its convergence (the package docstring has the scheme).

:class:`CoupledRun` sees the gas only through a :class:`foamcouple.gas_step.GasStep` (simpleFoam in a case:
:class:`foamcouple.foam.coupled_gas.FoamGasStep`; an analytic gas in the tests), tracks one window per outer
iteration (:mod:`foamcouple.coupling.window`), relaxes the sources, judges convergence
(:mod:`foamcouple.convergence`) and hands the rest to its parts: the files (:mod:`foamcouple.coupling.files`),
the checkpoint and journal (:mod:`foamcouple.coupling.checkpoint`, optional), the console table
(:mod:`foamcouple.coupling.console`) and the range guards (:mod:`foamcouple.coupling.guards`). It tells its
:class:`foamcouple.progress.RunReport` the outer iteration and phase it is in (status.json, the progress lines).
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np

from foamcouple import resume
from foamcouple.batch_means import batch_standard_error
from foamcouple.collider import Collider
from foamcouple.compute import set_threads
from foamcouple.convergence import Verdict, judge, relative_change, relative_noise
from foamcouple.coupling.checkpoint import TURBULENCE_ARRAYS, Checkpoint
from foamcouple.coupling.console import ConsoleTable
from foamcouple.coupling.files import RunFiles, particle_fields
from foamcouple.coupling.guards import Guards
from foamcouple.coupling.window import WindowResult, track_window
from foamcouple.foam.casedir import output_dir, require_setup_files
from foamcouple.foam.coupled_gas import FoamGasStep
from foamcouple.gas_field import GasField
from foamcouple.gas_step import GasSolve, GasStep, Sources
from foamcouple.mesh import AxisymmetricMesh
from foamcouple.physics.modulation import MODULATION_MODELS
from foamcouple.progress import RunReport
from foamcouple.psic import relax, residence_limited_coefficient, semi_implicit_sources, turbulence_sources
from foamcouple.scene import Scene
from foamcouple.timers import PhaseTimers
from foamcouple.tracker import Tracker

#: ``pressure_budget(mesh, scene, alpha, mass_flux, axial_velocity, axial_gas_force, dp_total, dp_gas_only, *,
#: wall_stress, pressure_force, gas_shear_change) -> dict`` of :mod:`foamcouple.post.budget` (the momentum budgets the convergence test reads) [Pa].
BudgetFunction = Callable[..., dict]


class CoupledRun:
    """The outer iterations of one coupled run against ``gas``; :meth:`run` iterates to convergence
    (resumable with a ``checkpoint``)."""

    def __init__(self, scene: Scene, gas: GasStep, *, budget: BudgetFunction, files: RunFiles,
                 checkpoint: Checkpoint | None = None, console: ConsoleTable | None = None,
                 mesh: AxisymmetricMesh | None = None, report: RunReport | None = None) -> None:
        self.scene, self.gas, self.pressure_budget = scene, gas, budget
        self.files, self.checkpoint = files, checkpoint
        self.report = report if report is not None else RunReport()
        self.console = console if console is not None else ConsoleTable(scene.scene.name, self.report)
        self.mesh = mesh if mesh is not None else AxisymmetricMesh.from_geometry(scene.geometry)
        self.volumes = self.mesh.ring_volumes()
        self.two_way = scene.coupling.mode == "two-way"
        self.tracker: Tracker | None = None
        self.collider = Collider(scene, self.volumes) if scene.has_collisions else None
        self.guards = Guards(scene, self.mesh)
        self.iteration = 0
        self.force = np.zeros((self.mesh.n_cells, 3))  # relaxed particleForce [m/s^2]
        self.sp = np.zeros(self.mesh.n_cells)  # relaxed particleSp [1/s]
        self.modulation = MODULATION_MODELS.pick(scene.coupling.turbulence_modulation)
        # relaxed particleSk, particleSkSp, particleSeps, particleSepsSp (turbulence modulation only)
        self.turbulence = ({name: np.zeros(self.mesh.n_cells) for name in TURBULENCE_ARRAYS}
                           if self.modulation.active and self.two_way else None)
        self.previous: dict[str, np.ndarray] = {}
        self.history: list[dict] = []
        self.gas_only_dp: float | None = None
        self.gas_only_shear: float | None = None  # the gas wall shear force of the gas alone [Pa]
        self.wall_time = 0.0
        self.converged = False
        self.verdict = Verdict({"alpha": "no outer iteration yet"})
        self.budget: dict | None = None

    # --- checkpoint state --------------------------------------------------------------------
    def _save(self, gas_time: str) -> None:
        arrays = self.tracker.state() | {f"previous_{k}": v for k, v in self.previous.items()}
        arrays |= {"force": self.force, "sp": self.sp} | (self.turbulence or {})
        meta = {"iteration": self.iteration, "gas_time": gas_time, "gas_only_dp": self.gas_only_dp,
                "gas_only_shear": self.gas_only_shear,
                "wall_time": self.wall_time, "converged": self.converged, "history": self.history,
                "failed": self.verdict.failed, "budget": self.budget}
        self.checkpoint.save(meta, arrays)

    def _restore(self, meta: dict, data: dict[str, np.ndarray]) -> None:
        self.iteration, self.gas_only_dp = meta["iteration"], meta["gas_only_dp"]
        self.gas_only_shear = meta.get("gas_only_shear")
        self.wall_time, self.converged, self.history = meta["wall_time"], meta["converged"], meta["history"]
        self.verdict, self.budget = Verdict(meta["failed"]), meta["budget"]
        self.force, self.sp = data["force"], data["sp"]
        if self.turbulence is not None:
            self.turbulence = {name: data[name] for name in self.turbulence}
        self.previous = {k[len("previous_"):]: v for k, v in data.items() if k.startswith("previous_")}
        if self.collider is not None and self.scene.collisions.g0 != "none":
            self.collider.alpha = self.previous.get("alpha")

    # --- one outer iteration -----------------------------------------------------------------
    def _solve_gas(self, timers: PhaseTimers) -> GasSolve | None:
        if self.iteration > 0 and not self.two_way:
            return None  # one-way: the gas does not see the particles
        self.report.phase("gas")
        with timers("gas"):
            result = self.gas.solve()
        if self.iteration == 0:
            self.gas_only_dp = self.gas.pressure_drop()
        return result

    def _tracker(self, gas: GasField, restored: dict | None) -> Tracker:
        if self.tracker is None:
            self.guards.wall_cells(gas)
            self.tracker = Tracker(self.scene, gas)
            if restored is not None:
                self.tracker.restore(restored)
        else:
            self.tracker.set_gas(gas)
        return self.tracker

    def _relax_sources(self, window: WindowResult, gas: GasField) -> None:
        coefficient = residence_limited_coefficient(window.beta, window.alpha, self.scene.particles.density,
                                                    window.velocity[:, 2], self.mesh.length / self.mesh.cells_axial)
        force, sp = semi_implicit_sources(coefficient, window.gas_force, window.gas_velocity, self.scene.gas.density)
        self.force = relax(self.force, force, self.scene.coupling.relaxation)
        self.sp = relax(self.sp, sp, self.scene.coupling.relaxation)
        if self.turbulence is not None:
            power = self.modulation.k_power(window.work_power[:, 0], window.work_power[:, 1])
            new = turbulence_sources(power, np.asarray(gas.k), np.asarray(gas.epsilon), self.scene.coupling.C_eps3,
                                     self.scene.gas.density)
            self.turbulence = {name: relax(self.turbulence[name], values, self.scene.coupling.relaxation)
                               for name, values in zip(TURBULENCE_ARRAYS, new)}

    def _sources(self) -> Sources:
        """The relaxed sources the gas sees next (the turbulence ones only with modulation)."""
        return Sources(self.force, self.sp, **(self.turbulence or {}))

    def _iterate(self, restored: dict | None) -> None:
        timers = PhaseTimers()
        began = time.perf_counter()
        self.report.begin_iteration(self.iteration)
        if self.checkpoint is not None:
            self.checkpoint.begin(self.iteration, self.gas.time_label())
        gas_result = self._solve_gas(timers)
        with timers("read"):
            gas = self.gas.field()
        self._tracker(gas, restored)
        shear = gas.wall_shear_force(self.tracker.continuous_fraction if self.tracker.pressure_force else None)
        if self.iteration == 0:
            self.gas_only_shear = shear
        self.report.phase("track")
        window = track_window(self.scene, self.tracker, self.collider, self.volumes, self.iteration, timers,
                              self.report)
        self.guards.one_sided(window, self.tracker.parcel_weight)
        self.guards.check_range(window)
        rho = self.scene.gas.density
        applied = rho * (self.force[:, 2] - self.sp * gas.u_z)  # the axial source the gas just saw [N/m^3]
        if self.two_way:
            self._relax_sources(window, gas)
        if self.collider is not None and self.scene.collisions.g0 != "none":
            self.collider.alpha = window.alpha  # g0 from the window mean, not the noisy instantaneous alpha
        self.report.phase("write")
        with timers("write"):
            gas_time = self.gas.publish(particle_fields(window), self._sources() if self.two_way else None)
            self.files.statistics(window)
            self.files.snapshot(self.tracker, self.iteration, gas_time)
        self.report.phase("post-iteration")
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
        self.budget = self._budget(window, gas, shear)
        row |= {key: self.budget.get(key, math.nan) for key in ("dp_total_Pa", "dp_budget_residual_Pa",
                                                                  "drag_budget_residual_Pa")}
        self.verdict = judge(row, iteration=self.iteration, two_way=self.two_way,
                             tolerance=self.scene.coupling.tolerance, budget=self.budget if self.two_way else None)
        self.converged = self.verdict.converged
        row["converged"] = self.converged
        self.history.append(row)
        self.iteration += 1
        self.files.history(self.history)
        if self.checkpoint is not None:
            self._save(gas_time)
        self._report_done()
        self.console.row(row)

    def _report_done(self) -> None:
        """The status after the outer iterations done so far: their number, wall times and convergence."""
        totals = [row["wall_time_s"] for row in self.history]
        self.report.wall_time(self.wall_time)
        self.report.update(iteration=self.iteration, converged=bool(self.converged) if self.history else None,
                           iteration_wall_times_s=[b - a for a, b in zip([0.0, *totals], totals)])

    def _rows(self, values: np.ndarray, mean: bool = False) -> np.ndarray:
        """Cross-section integral (or mean) per axial row: the axial profile, far less noisy than cells."""
        nz, nr = self.mesh.cells_axial, self.mesh.cells_radial
        volumes = self.volumes.reshape(nz, nr)
        rows = (values.reshape(nz, nr) * volumes).sum(axis=1)
        return rows / volumes.sum(axis=1) if mean else rows

    def _budget(self, window: WindowResult, gas: GasField, shear: float) -> dict:
        """The momentum budgets of the window against the gas solved at this outer iteration [Pa] (``shear``: its
        gas wall shear force)."""
        dp_total = self.gas.pressure_drop()
        area = math.pi * self.mesh.radius**2
        wall_stress = window.wall_impulse / (window.window_time * area) if window.window_time > 0 else 0.0
        pressure_force = 0.0
        if self.tracker.pressure_force:  # model A: -V_p dp/dz on the particles, per unit cross-section
            dp_dz = gas.density * self.tracker.pressure_gradient[:, 1]
            pressure_force = float(-np.sum(window.alpha * self.volumes * dp_dz) / area)
        shear_change = shear - self.gas_only_shear if self.two_way and self.gas_only_shear is not None else 0.0
        budget = self.pressure_budget(self.mesh, self.scene, window.alpha, window.mass_flux, window.velocity[:, 2],
                                      window.gas_force[:, 1], dp_total, self.gas_only_dp if self.two_way else None,
                                      wall_stress=wall_stress, pressure_force=pressure_force,
                                      gas_shear_change=shear_change)
        if not self.two_way:
            budget.pop("drag_budget_residual_Pa")
        return budget

    # --- the run -----------------------------------------------------------------------------
    def run(self) -> dict:
        """Iterate to convergence or ``coupling.max_iterations`` (from the checkpoint, when there is one); write
        the history and ``coupling.json``. The summary's ``converged`` says which, ``convergence_failures``
        what failed."""
        loaded = self.checkpoint.load() if self.checkpoint is not None else None
        restored = None
        if loaded is not None:
            self._restore(*loaded)
            restored = loaded[1]
            self._report_done()
            self.console.resumed(self.iteration)
        while not self.converged and self.iteration < self.scene.coupling.max_iterations:
            self._iterate(restored)
            restored = None
        if restored is not None:  # nothing was left to do: rebuild the state for the summary
            self._tracker(self.gas.field(), restored)
            self.files.history(self.history)  # from the checkpoint: a lost or damaged history.csv comes back as it was
        summary = self._summary()
        self.files.summary(summary)
        self.console.finished(converged=self.converged, iterations=self.iteration, wall_time=self.wall_time,
                              max_iterations=self.scene.coupling.max_iterations, advice=self.verdict.advice())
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
    """``foamcouple run`` for a riser with particles in the OpenFOAM case ``case_dir`` (``budget``:
    :func:`foamcouple.post.budget.pressure_budget`, which :func:`foamcouple.verbs.run` passes). ``restart``:
    move the previous results aside (the gas logs of its outer iterations with them) and start over. Reports
    through a :class:`~foamcouple.progress.RunReport` (log.foamcouple, progress, status.json). The caller holds
    the case lock (:func:`foamcouple.verbs.run`)."""
    case_dir = Path(case_dir)
    require_setup_files(case_dir)  # before the lock and the report write into it
    out = output_dir(case_dir)
    set_threads(scene.run.threads)
    mesh = AxisymmetricMesh.from_geometry(scene.geometry)
    with RunReport.for_scene(scene, case_dir, out, max_iterations=scene.coupling.max_iterations) as report:
        gas = FoamGasStep(scene, case_dir, report)
        run = CoupledRun(scene, gas, budget=budget, files=RunFiles(out),
                         checkpoint=Checkpoint(scene, case_dir, out, mesh), console=ConsoleTable(case_dir, report),
                         mesh=mesh, report=report)
        with gas.running():
            gas.prepare(mesh)
            if restart:
                resume.restart(case_dir, out, say=report.say)
            return run.run()
