"""The coupled loop's gas step in an OpenFOAM case (:class:`foamcouple.gas_step.GasStep`): the gas solver from the
latest time with the sources written there, the gas read back, the particle fields and the sources written
into the latest time directory. The solve of outer iteration k (the report's
:attr:`~foamcouple.progress.RunReport.iteration`) logs to ``log.<solver>.k``, ``log.<solver>`` being the latest.
With ``run.np`` > 1 the case is decomposed once per run (the first solve), the later solves take only the latest
fields to the ranks, and ``processor*`` goes when the run ends (:meth:`FoamGasStep.running`).

At the top of :mod:`foamcouple.foam` with :mod:`foamcouple.foam.gas` (nothing in ``foam`` imports it).
"""

from __future__ import annotations

from collections.abc import Iterator
from contextlib import contextmanager

import numpy as np

from foamcouple.case import Case
from foamcouple.errors import warn
from foamcouple.foam import fields as foam_fields
from foamcouple.foam.runner import GasRunResult, check_mesh_matches, mesh_case, processors_removed, run_gas_solver
from foamcouple.foam.summary import kinematic_pressure_drop
from foamcouple.gas_field import GasField
from foamcouple.gas_step import Sources
from foamcouple.mesh import AxisymmetricMesh
from foamcouple.progress import RunReport
from foamcouple.scene import Scene


class FoamGasStep:
    """The scene's gas solver (simpleFoam or particleSimpleFoam) in ``case`` for the scene's gas
    (:class:`foamcouple.gas_step.GasStep`), its progress told to ``report``."""

    def __init__(self, scene: Scene, case: Case, report: RunReport | None = None) -> None:
        self.scene, self.case = scene, case
        self.report = report if report is not None else RunReport()
        self._decomposed = False

    @contextmanager
    def running(self) -> Iterator[FoamGasStep]:
        """The run's span: with ``run.np`` > 1 the hint when the mesh is too small to gain from MPI, and the
        case's ``processor*`` removed when the run ends, however it ends."""
        with processors_removed(self.case, self.scene):
            yield self

    def prepare(self, mesh: AxisymmetricMesh) -> None:
        """Mesh the case (once) and check its mesh is the scene's."""
        mesh_case(self.case)
        check_mesh_matches(self.case, mesh)

    def time_label(self) -> str:
        return self.case.latest_time.name

    def solve(self) -> GasRunResult:
        result = run_gas_solver(self.case, self.scene, report=self.report, log_index=self.report.iteration or 0,
                                decomposed=self._decomposed)
        self._decomposed = self.scene.run.np > 1
        if not result.converged and result.iterations >= self.scene.gas.max_iterations:
            warn(f"{self.scene.gas.solver} reached gas.max_iterations={self.scene.gas.max_iterations} without meeting "
                 "residualControl")
        return result

    def field(self) -> GasField:
        return foam_fields.read_gas_field(self.case, self.scene)

    def pressure_drop(self) -> float:
        return self.scene.gas.density * kinematic_pressure_drop(self.case)

    def publish(self, particle_fields: dict[str, np.ndarray], sources: Sources | None) -> str:
        """The particle fields and (two-way) ``particleForce``/``particleSp`` (and, with turbulence modulation,
        ``particleSk``/``particleSkSp``/``particleSeps``/``particleSepsSp``) into the latest time directory."""
        time_dir = self.case.latest_time
        patches = foam_fields.patch_types(self.case)
        written = dict(particle_fields)
        if sources is not None:
            written |= sources.fields()
        for name, values in written.items():
            foam_fields.write_cell_field(time_dir, name, values, patches)
        return time_dir.name
