"""``foamcouple run`` of a gas-only case: mesh, solve the gas to convergence, write its summary.

The top of :mod:`foamcouple.foam` (it uses the runner, the summary and the case layout; nothing in ``foam``
imports it), so that the runner no longer reaches up into the summary and the fields. The run reports as
every run does (:class:`foamcouple.progress.RunReport`: ``log.foamcouple``, progress, ``status.json``); the
solver logs to ``log.<solver>``.
"""

from __future__ import annotations

import time

from foamcouple import atomic
from foamcouple.case import Case
from foamcouple.foam.library import openfoam_version
from foamcouple.foam.runner import mesh_case, openfoam_bin_dir, processors_removed, run_gas_solver
from foamcouple.foam.summary import gas_summary
from foamcouple.progress import RunReport
from foamcouple.provenance import provenance
from foamcouple.scene import Scene


def run_gas_case(scene: Scene, case: Case) -> dict:
    """Mesh, solve the gas to convergence and write ``postProcessing/foamcouple/summary.json``."""
    case.require_setup_files()
    openfoam_bin_dir()  # no OpenFOAM: the one-line error before anything is written
    with RunReport.for_scene(scene, case) as report:
        began = time.perf_counter()
        mesh_case(case)
        report.phase("gas")
        with processors_removed(case, scene):
            result = run_gas_solver(case, scene, report=report)
        report.phase("write")
        summary = gas_summary(scene, case, result)
        summary["wall_time_s"] = time.perf_counter() - began
        summary["provenance"] = provenance(scene, openfoam_version())
        path = case.summary_file
        atomic.write_json(path, summary)
        report.update(iteration=1, converged=bool(result.converged))
        state = "converged" if result.converged else "NOT converged"
        report.say(f"foamcouple: gas {state} in {result.iterations} iterations; summary in {path}")
    return summary
